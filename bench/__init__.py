"""Benchmarks (not tests): each module has main() printing its figures and ratios."""
