"""humanvib application layer: the command line and the HTTP service."""
