"""Speed and accuracy benchmarks, run on purpose with ``make bench`` (not part of ``make test``)."""
