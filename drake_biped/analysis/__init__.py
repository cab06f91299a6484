"""Records apart from runs: the log format (records), judging a log (judge, metrics), the
figures of a run and of compared runs, the comparisons, the agreement check between runs."""
