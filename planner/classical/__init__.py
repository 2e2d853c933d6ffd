"""Classical engines: the in-process search, engine calls in supervised children, world products."""
