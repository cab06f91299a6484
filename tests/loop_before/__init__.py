"""The loop's systems as they were before the loop around the tick was made cheaper (commit
125c078), frozen: tests/test_loop_identity.py builds each scenario with them and with today's,
and the two walks must log the same bits."""
