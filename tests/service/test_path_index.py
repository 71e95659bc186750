"""The path index in front of the app's routes finds, for every path and method it holds,
the route that Starlette's walk along the route list finds, and leaves the rest to the walk."""

from __future__ import annotations

import asyncio
from typing import Any

import httpx
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from starlette.routing import Match

from service.app import create_app
from service.server.path_index import PathIndex
from service.settings import Settings

APP = create_app(Settings(log_level="warning"))
INDEX = APP.router.routes[0]
WALKED = APP.router.routes[1:]  # the list as it was before the index stood first


def _scope(path: str, method: str, root_path: str = "") -> dict[str, Any]:
    return {"type": "http", "path": path, "method": method, "root_path": root_path,
            "headers": [], "query_string": b""}


def _walk(routes: list[Any], scope: dict[str, Any]) -> Any:
    """The route the router's walk answers with: the first full match."""
    for route in routes:
        if route.matches(scope)[0] is Match.FULL:
            return route
    return None


def _requests() -> list[tuple[str, str]]:
    """Every path and method the app's routes name, and a method each path has not."""
    asked = set()
    for route in WALKED:
        for method in getattr(route, "methods", None) or ():
            asked.add((route.path, method))
            asked.add((route.path, "DELETE"))
    return sorted(asked)


def test_the_index_stands_first_and_holds_the_fixed_paths():
    assert isinstance(INDEX, PathIndex)
    assert ("/v1/jacobian", "POST") in INDEX._routes
    assert ("/healthz", "GET") in INDEX._routes and ("/healthz", "HEAD") in INDEX._routes
    assert not any("{" in path for path, _ in INDEX._routes)


@pytest.mark.parametrize(("path", "method"), _requests())
def test_the_index_finds_the_route_the_walk_finds(path, method):
    """Held: the index's full match is the walk's route, with the same child scope. Not
    held: a method the path has not is a partial match, as it is for the walk's routes (which
    go on to look for a full one); a path with parameters is no match, and the walk decides."""
    scope = _scope(path, method)
    match, child = INDEX.matches(scope)
    walked = _walk(WALKED, scope)
    if match is Match.FULL:
        assert child["route"] is walked
        assert child == walked.matches(scope)[1]
        assert INDEX.path_format == walked.path_format
    elif match is Match.PARTIAL:
        assert (path, method) not in INDEX._routes
        assert any(route.matches(scope)[0] is Match.PARTIAL for route in WALKED)
        assert walked is None or not isinstance(walked, APIRoute)
    else:
        assert match is Match.NONE
        assert (path, method) not in INDEX._routes
        assert walked is None or "{" in path or not isinstance(walked, APIRoute)


def test_a_root_path_is_left_to_the_walk():
    assert INDEX.matches(_scope("/api/healthz", "GET", root_path="/api"))[0] is Match.NONE


def test_a_fixed_path_that_a_route_with_parameters_before_it_matches_is_not_held():
    """``/items/{name}`` before ``/items/all``: the walk answers ``/items/all`` with the
    first; so does the app with the index."""
    app = FastAPI()

    @app.get("/items/{name}")
    def item(name: str) -> dict[str, str]:
        return {"item": name}

    @app.get("/items/all")
    def every() -> dict[str, str]:  # pragma: no cover (shadowed, as in FastAPI)
        return {"items": "all"}

    @app.get("/other")
    def other() -> dict[str, str]:
        return {"other": "yes"}

    index = PathIndex(app.router.routes)
    assert ("/items/all", "GET") not in index._routes
    assert ("/other", "GET") in index._routes


def test_answers_through_the_index():
    """Through the whole app: the route found answers, a method the path has not gets the 405
    with all the path's methods in Allow, a path with parameters is still found."""

    async def run() -> list[httpx.Response]:
        transport = httpx.ASGITransport(app=APP)
        async with httpx.AsyncClient(transport=transport, base_url="http://x") as client:
            return [await client.get("/healthz"), await client.head("/healthz"),
                    await client.post("/healthz"), await client.get("/v1/jacobian"),
                    await client.get("/v1/robots/panda"), await client.get("/nowhere"),
                    await client.get("/metrics")]

    healthz, head, post, get_jacobian, panda, nowhere, metrics = asyncio.run(run())
    assert healthz.status_code == 200 and healthz.json() == {"status": "ok"}
    assert head.status_code == 200 and head.content == b""
    # /healthz is declared with GET and HEAD (service/routes/health.py); /v1/jacobian POST
    assert post.status_code == 405 and post.headers["allow"] == "GET, HEAD"
    assert post.json()["detail"][0]["type"] == "method_not_allowed"  # the app's error form
    assert get_jacobian.status_code == 405 and get_jacobian.headers["allow"] == "POST"
    assert panda.status_code == 200 and panda.json()["name"] == "panda"
    assert nowhere.status_code == 404
    counted = 'method="POST",route="/healthz",status="405"'  # under its path, not "unmatched"
    assert any(counted in line and line.split()[-1] != "0.0" for line in
               metrics.text.splitlines() if line.startswith("kinematics_requests_total"))


def test_a_method_the_path_has_not_still_reaches_a_later_route_that_has_it():
    """``GET /things`` is held; ``POST /things`` is matched in full only by ``/{name}`` later
    in the list: the walk goes on past the index's partial match, as past a route's."""
    app = FastAPI()

    @app.get("/things")
    def things() -> dict[str, str]:
        return {"things": "listed"}

    @app.post("/{name}")
    def made(name: str) -> dict[str, str]:
        return {"made": name}

    @app.delete("/other")
    def gone() -> dict[str, str]:  # pragma: no cover (not asked)
        return {"gone": "yes"}

    app.router.routes.insert(0, PathIndex(app.router.routes))

    async def run() -> list[httpx.Response]:
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://x") as client:
            return [await client.post("/things"), await client.put("/things"),
                    await client.put("/other")]

    posted, put, other = asyncio.run(run())
    assert posted.status_code == 200 and posted.json() == {"made": "things"}
    # PUT: no route has it; /things is answered by GET /things and POST /{name}
    assert put.status_code == 405 and put.headers["allow"] == "GET, POST"
    assert other.status_code == 405 and other.headers["allow"] == "DELETE, POST"
