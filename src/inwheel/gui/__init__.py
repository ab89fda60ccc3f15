"""``inwheel gui``: the design studio in the browser (docs/gui.md).

A local web application: :mod:`inwheel.gui.server` is a small Starlette (ASGI) app served by
uvicorn, with JSON endpoints that call the library (design, analyze, optimize, export,
report, castigliano) and a static front end (``static/``) that draws with Plotly.js, served
from the ``plotly`` package's own ``plotly.min.js`` (no network). Nothing here computes a
result the library does not: the server parses, calls and serializes.

Imported only by the ``gui`` command, so ``inwheel --help`` does not load the web stack.
"""
