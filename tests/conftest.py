"""Test-session settings.

Under mutation testing (``make mutation``: mutmut sets ``MUTANT_UNDER_TEST``) Hypothesis does not
shrink a failing example: a mutant is killed by the first failure, and shrinking it only spends the
worker's time budget (the mutant would be reported as a timeout instead of a kill).
"""

import os

from hypothesis import Phase, settings

if os.environ.get("MUTANT_UNDER_TEST") is not None:
    settings.register_profile("mutation", phases=[Phase.explicit, Phase.reuse, Phase.generate], database=None)
    settings.load_profile("mutation")
