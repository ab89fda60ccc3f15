"""CLI command groups, one module each, discovered by :func:`inwheel.cli.build_parser`.

Each module defines ``register(subparsers) -> None``; a parser's ``func(args) -> int`` does
the work. Commands hold no numerics: they parse, call the public API, and present.
"""
