"""The HTTP machinery: the protocol and its limits, the dispatch between the event loop
and the compute processes, observability, and the command line."""
