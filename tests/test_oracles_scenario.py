"""(placeholder: filled by the mutation-testing work of issue 12)"""
