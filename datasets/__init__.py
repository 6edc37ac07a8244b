"""Reference data shipped with humanvib: subjects (Table B) and parameter sets.

Every file names its source in the thesis; see ``datasets/README.md``.
"""
