"""The browser page at ``/`` and the API documentation at ``/docs`` (Swagger UI), every asset
served from the package (``service/static``), so that they work without internet. (No ReDoc:
its page fetches its logo from redoc.ly whatever the options.)"""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles

from service.server.dispatch import StaticRoute

STATIC = Path(__file__).resolve().parents[1] / "static"
VENDOR = "/static/vendor"

router = APIRouter(include_in_schema=False, route_class=StaticRoute)


def static_files() -> StaticFiles:
    """``/static``: the page's own files and the vendored libraries."""
    return StaticFiles(directory=STATIC)


@router.get("/")
async def page() -> FileResponse:
    return FileResponse(STATIC / "index.html", media_type="text/html; charset=utf-8")


@router.get("/docs")
async def swagger_ui() -> HTMLResponse:
    return get_swagger_ui_html(openapi_url="/openapi.json", title="Kinematics service: API",
                               swagger_js_url=f"{VENDOR}/swagger-ui/swagger-ui-bundle.js",
                               swagger_css_url=f"{VENDOR}/swagger-ui/swagger-ui.css",
                               swagger_favicon_url="/static/favicon.svg",
                               # no schema badge from validator.swagger.io
                               swagger_ui_parameters={"validatorUrl": None})
