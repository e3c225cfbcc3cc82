"""Speed benchmarks, run by ``make bench``; each prints ratios against an in-process baseline."""
