"""humanvib model core: subject-specific vibratory models of the human body.

Dependency direction: ``models`` uses numpy and scipy only; ``identification``
builds on it and ``app`` on both.
"""
