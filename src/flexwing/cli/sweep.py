"""``flexwing sweep`` (to be filled in: issue 5)."""
