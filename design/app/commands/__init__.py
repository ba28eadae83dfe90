"""One module per command of the command line; each has ``add_parser(subparsers)`` and
``run(args) -> int``."""
