"""The app's routes of a fixed path found by one lookup, not by a walk along the route list.

FastAPI's router asks every route in turn whether it matches. A request for the tenth route
asked nine others first (a quarter of a microsecond each, in Python), and ``/healthz``
answered ``GET`` only after its ``HEAD`` route had matched it in part. :class:`PathIndex`
stands first in the list and answers for the routes of a fixed path: it looks the path and
method up, and lets the route found match the request as it always did (its scope, its
checks). Anything it does not hold (another method, a path with parameters, a mount, a
``root_path``) it leaves to the walk along the list, which is unchanged behind it.
"""

from __future__ import annotations

from collections.abc import Iterable

from fastapi.routing import APIRoute
from starlette.routing import BaseRoute, Match
from starlette.types import Receive, Scope, Send

_NO_MATCH: tuple[Match, Scope] = (Match.NONE, {})


class PathIndex(BaseRoute):
    """The fixed-path :class:`APIRoute` s of ``routes`` by path and method (the first in the
    list for each, as the router would find it); a path that a route with parameters or a
    mount before it could also match is not indexed (the walk decides it)."""

    def __init__(self, routes: Iterable[BaseRoute]) -> None:
        self._routes: dict[tuple[str, str], APIRoute] = {}
        before: list[BaseRoute] = []  # routes the index does not hold, in the list's order
        for route in routes:
            if not isinstance(route, APIRoute) or "{" in route.path:
                before.append(route)
                continue
            for method in route.methods or ():
                if (route.path, method) in self._routes or _matched_by(before, route.path,
                                                                       method):
                    continue
                self._routes[route.path, method] = route
        self.path_format: str | None = None
        """The path of the route last matched: FastAPI's router reads it (for its telemetry)
        right after :meth:`matches`, with no ``await`` between."""

    def __len__(self) -> int:
        return len(self._routes)

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        if scope["type"] != "http" or scope.get("root_path"):
            return _NO_MATCH
        route = self._routes.get((scope["path"], scope["method"]))
        if route is None:
            return _NO_MATCH
        found = route.matches(scope)
        if found[0] is Match.FULL:
            self.path_format = route.path_format
            return found
        return _NO_MATCH

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        """The matched route answers (``scope["route"]``, which its match set)."""
        await scope["route"].handle(scope, receive, send)


def _matched_by(routes: Iterable[BaseRoute], path: str, method: str) -> bool:
    """Whether one of ``routes`` matches a request for ``path`` with ``method`` (in full)."""
    scope = {"type": "http", "path": path, "method": method, "root_path": "", "headers": []}
    return any(route.matches(scope)[0] is Match.FULL for route in routes)
