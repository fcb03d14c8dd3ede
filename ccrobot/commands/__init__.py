"""Sub-commands of the ``ccrobot`` CLI.

Each module in this package defines ``NAME`` (the sub-command), ``HELP`` (one
line), ``configure(parser)`` (adds arguments to an ``argparse`` parser) and
``run(args) -> int`` (the exit code). Modules are discovered automatically;
keep their top-level imports light (import heavy libraries inside ``run``).
"""
