"""``flexwing reproduce`` and ``flexwing animate`` (to be filled in: issue 3)."""
