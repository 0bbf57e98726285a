"""Subcommands of the ``pinchgrasp`` command line beyond ``demo`` and ``hands``.

Each module has ``add_parser(subparsers)``, registering its subcommand with
``set_defaults(func=run)`` where ``run(args) -> int`` returns the exit status.
"""
