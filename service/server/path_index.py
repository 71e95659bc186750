"""The app's routes of a fixed path found by one lookup, not by a walk along the route list.

FastAPI's router asks every route in turn whether it matches. A request for the tenth route
asked nine others first (a quarter of a microsecond each, in Python), and ``/healthz``
answered ``GET`` only after its ``HEAD`` route had matched it in part. :class:`PathIndex`
stands first in the list and answers for the routes of a fixed path: it looks the path and
method up, and lets the route found match the request as it always did (its scope, its
checks). Anything it does not hold (a path with parameters, a mount, a ``root_path``) it
leaves to the walk along the list, which is unchanged behind it.

A method that a path it holds does not have is a partial match, as Starlette's routes answer
it: the walk goes on, and answers with a route that matches in full if one does; if none does,
the index answers 405 with every method of the path in ``Allow`` (the walk's first partial
match, ``/healthz``'s HEAD route, named only its own: ``Allow: HEAD`` to a POST).
"""

from __future__ import annotations

from collections.abc import Iterable

from fastapi import HTTPException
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
        listed = list(routes)
        for route in listed:
            if not isinstance(route, APIRoute) or "{" in route.path:
                before.append(route)
                continue
            for method in route.methods or ():
                if (route.path, method) in self._routes or _matched_by(before, route.path,
                                                                       method):
                    continue
                self._routes[route.path, method] = route
        self._first = {path: route for (path, _), route in reversed(self._routes.items())}
        """The first route of each path held: the one a 405 is counted under."""
        self._allow = {path: ", ".join(sorted(_methods(listed, path)))
                       for path in self._first}
        """Each path's ``Allow`` header: the methods of every route of the path."""
        self._partial: tuple[Match, Scope] = (Match.PARTIAL, {"route": self})
        """A method the path has not: the walk goes on (and this index answers 405 if no
        route matches in full)."""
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
            first = self._first.get(scope["path"])
            if first is None:
                return _NO_MATCH
            self.path_format = first.path_format
            return self._partial
        found = route.matches(scope)
        if found[0] is Match.FULL:
            self.path_format = route.path_format
            return found
        return _NO_MATCH

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        """The matched route answers (``scope["route"]``, which its match set); for a method
        the path has not, 405 with the path's methods (counted under its first route)."""
        route = scope["route"]
        if route is not self:
            await route.handle(scope, receive, send)
            return
        path = scope["path"]
        scope["route"] = self._first[path]
        raise HTTPException(status_code=405, headers={"Allow": self._allow[path]})


def _probe(path: str, method: str) -> Scope:
    """The scope of a request for ``path`` with ``method``, to ask routes whether they match."""
    return {"type": "http", "path": path, "method": method, "root_path": "", "headers": []}


def _matched_by(routes: Iterable[BaseRoute], path: str, method: str) -> bool:
    """Whether one of ``routes`` matches a request for ``path`` with ``method`` (in full)."""
    scope = _probe(path, method)
    return any(route.matches(scope)[0] is Match.FULL for route in routes)


def _methods(routes: Iterable[BaseRoute], path: str) -> set[str]:
    """The methods of every route in ``routes`` that matches ``path`` (for some method)."""
    scope = _probe(path, "")  # a method no route has: a route of the path matches in part
    methods: set[str] = set()
    for route in routes:
        if route.matches(scope)[0] is not Match.NONE:
            methods |= getattr(route, "methods", None) or set()
    return methods
