# Task-space feedback linearization F = F_hat - A s (eq. 19 without the switching term).
agent: ctc
extends: table2
