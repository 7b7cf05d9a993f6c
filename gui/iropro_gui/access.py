"""Who may open the GUI (an access token) and who may drive the robot (one client at a time).

Why: the GUI moves a robot. On 127.0.0.1 only people logged in on this machine reach it; bound
to any other address, anyone on the network could. viser has no authentication of its own, so
:func:`install_gate` puts a token check in front of it, on viser's own socket: its HTTP server
and its websocket are one ``websockets`` server, whose ``process_request`` hook sees every
request (the page, its files and the websocket upgrade) before viser does. A request without
the token (``?token=...`` in the URL, or the cookie the first good request sets) is answered
``403`` with an "access denied" page and never reaches viser; a websocket that slipped in
anyway (one opened in the instant between viser starting and the hook being set) is closed
before any scene or control is sent to it.

Why one driver: two people clicking at the same robot is a collision waiting to happen. Every
browser tab is a client; :class:`DriverSeat` says which one drives, and :func:`install_seat`
drops every control message (clicks, edits, drags) of the others before viser dispatches it.
STOP and the hand-over button work for everyone.
"""

from __future__ import annotations

import gc
import hmac
import html
import ipaddress
import secrets
import threading
from typing import Any, Callable, Iterable, Optional
from urllib.parse import parse_qs, urlsplit

LOOPBACK_NAMES = ("localhost", "ip6-localhost")
#: Messages a watching client may send: its own camera and answers to the server's requests.
WATCHER_MESSAGES = frozenset(
    {"ViewerCameraMessage", "GetRenderResponseMessage", "LocalStorageGetItemResponseMessage", "FileTransferPartAck"}
)
#: Messages that carry a GUI element's uuid (a watcher may press the few open to everyone).
GUI_MESSAGES = frozenset({"GuiUpdateMessage", "GuiButtonHoldMessage"})

DENIED_PAGE = """<!doctype html><html><head><meta charset="utf-8"><title>Access denied</title></head>
<body style="font-family:sans-serif;max-width:40em;margin:3em auto">
<h1>Access denied</h1>
<p>This page controls a robot, so it needs its access token. Open the full address the GUI
printed when it started (it ends in <code>?token=...</code>), or ask the person running it.</p>
</body></html>"""


def is_loopback(host: str) -> bool:
    """True for addresses only this machine can reach (127.0.0.0/8, ::1, localhost)."""
    if host.lower() in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def new_token() -> str:
    """A fresh random access token (128 bits, URL-safe)."""
    return secrets.token_urlsafe(16)


class AccessGate:
    """The token check: ``?token=`` in the URL or the ``iropro_token_<port>`` cookie."""

    def __init__(self, token: str, port: int) -> None:
        if not token or any(c.isspace() or c in ";,\"'" for c in token):
            raise ValueError(
                f"access token {token!r}: use letters, digits, '-' or '_' (or leave it out for a random one)"
            )
        self.token = token
        self.cookie = f"iropro_token_{port}"

    def _query_token(self, path: str) -> Optional[str]:
        vals = parse_qs(urlsplit(path).query).get("token")
        return vals[0] if vals else None

    def _cookie_token(self, cookie_header: str) -> Optional[str]:
        for part in cookie_header.split(";"):
            name, _, value = part.strip().partition("=")
            if name == self.cookie:
                return value
        return None

    def allows(self, path: str, cookie_header: str = "") -> bool:
        """Whether a request for ``path`` with this ``Cookie`` header carries the token."""
        given = self._query_token(path) or self._cookie_token(cookie_header) or ""
        return hmac.compare_digest(given.encode(), self.token.encode())

    def set_cookie(self) -> str:
        """The ``Set-Cookie`` value that lets the page's later requests (files, websocket) in."""
        return f"{self.cookie}={self.token}; Path=/; HttpOnly; SameSite=Strict"

    def url(self, base: str) -> str:
        return f"{base.rstrip('/')}/?token={self.token}"


def _websockets_server(port: int) -> Any:
    """The ``websockets`` server object viser listens with on ``port`` (viser keeps it private)."""
    from websockets.asyncio.server import Server

    for obj in gc.get_objects():
        if isinstance(obj, Server):
            srv = getattr(obj, "server", None)
            socks = getattr(srv, "sockets", None) or ()
            if any(s.getsockname()[1] == port for s in socks):
                return obj
    raise RuntimeError(
        f"cannot put the access-token check in front of viser on port {port} (its websockets server was not "
        "found: a viser version this GUI does not know?); refusing to serve the robot to the network. "
        "Use --host 127.0.0.1."
    )


def install_gate(server: Any, gate: AccessGate) -> None:
    """Refuse every request without the token on ``server``'s socket (HTTP 403) and close any
    websocket that connected without it; a good request with ``?token=`` gets the cookie."""
    import http

    from websockets.datastructures import Headers
    from websockets.http11 import Response

    ws_server = _websockets_server(server.get_port())
    inner = ws_server.process_request

    def check(connection: Any, request: Any) -> Any:
        cookies = request.headers.get("Cookie", "")
        if not gate.allows(request.path, cookies):
            body = DENIED_PAGE.encode()
            headers = Headers({"Content-Type": "text/html; charset=utf-8", "Content-Length": str(len(body))})
            return Response(http.HTTPStatus.FORBIDDEN, "Forbidden", headers, body)
        response = inner(connection, request) if inner is not None else None
        if response is not None and gate._query_token(request.path):
            response.headers["Set-Cookie"] = gate.set_cookie()
        return response

    ws_server.process_request = check
    infra = server._websock_server

    async def close_if_denied(conn: Any) -> None:
        raw = infra._live_connections.get(conn.client_id)
        req = getattr(raw, "request", None)
        if raw is not None and (req is None or not gate.allows(req.path, req.headers.get("Cookie", ""))):
            await raw.close(1008, "access denied: open the URL with the access token")

    infra._client_connect_cb.insert(0, close_if_denied)


def disable_share(server: Any) -> None:
    """No "share" (a public URL through viser's relay) on a robot's page: hide the button and
    drop the request, so a hand-made message cannot open a tunnel either."""
    from viser import _messages

    server.gui.configure_theme(show_share_button=False)
    for msg in (_messages.ShareUrlRequest, _messages.ShareUrlDisconnect):
        if msg in server._websock_server._incoming_handlers:
            server._websock_server.unregister_handler(msg)


class DriverSeat:
    """Which client drives. The first client drives; others watch until they take control.
    When the driver leaves and one client remains, that one drives (a reloaded page comes back
    as a new client); with several left, nobody drives until one presses "Take control" (or
    until only one is left)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.clients: list[int] = []
        self.driver: Optional[int] = None

    def join(self, cid: int) -> None:
        with self._lock:
            if cid not in self.clients:
                self.clients.append(cid)
            if self.driver is None:
                self.driver = cid

    def leave(self, cid: int) -> None:
        with self._lock:
            if cid in self.clients:
                self.clients.remove(cid)
            if self.driver == cid:
                self.driver = None
            if self.driver is None and len(self.clients) == 1:
                self.driver = self.clients[0]

    def take(self, cid: int) -> Optional[int]:
        """``cid`` drives from now on; returns who drove before (None: nobody)."""
        with self._lock:
            before, self.driver = self.driver, cid
            if cid not in self.clients:
                self.clients.append(cid)
            return before

    def drives(self, cid: int) -> bool:
        return self.driver is not None and cid == self.driver

    def allows(self, cid: int, message: Any, open_uuids: Iterable[str], server_uuids: Any) -> bool:
        """May client ``cid`` send ``message``? The driver may send anything; a watcher only its
        camera, answers, and clicks on the elements in ``open_uuids`` (STOP, Take control) or
        on elements that are not the shared GUI's (``server_uuids``: its own seat controls)."""
        if self.drives(cid):
            return True
        kind = type(message).__name__
        if kind in WATCHER_MESSAGES:
            return True
        if kind in GUI_MESSAGES:
            uuid = getattr(message, "uuid", None)
            return uuid in set(open_uuids) or uuid not in server_uuids
        return False


def install_seat(
    server: Any, seat: DriverSeat, open_uuids: Callable[[], Iterable[str]], refused: Callable[[int, Any], None]
) -> None:
    """Drop the control messages of clients that do not drive, before viser dispatches them;
    ``refused(client_id, message)`` tells the client (and puts its widget back)."""
    infra = server._websock_server
    inner = infra._handle_incoming_message

    async def guarded(client_id: int, message: Any) -> None:
        if seat.allows(client_id, message, open_uuids(), server.gui._gui_input_handle_from_uuid):
            await inner(client_id, message)
        else:
            refused(client_id, message)

    infra._handle_incoming_message = guarded


#: A watcher's gizmo messages: its drag is refused, so its gizmo must go back to the server's pose.
DRAG_MESSAGES = frozenset(
    {"TransformControlsUpdateMessage", "TransformControlsDragStartMessage", "TransformControlsDragEndMessage"}
)


def resync(server: Any, client_id: int, message: Any) -> None:
    """Send a refused GUI edit's element, or a refused drag's gizmo, back to that client as the
    server has it.

    Why the gizmo: the browser moves a transform control on its own while the mouse drags it and
    only tells the server; a refused drag never reaches viser, so nothing would tell the watcher's
    page that its gizmo did not move. The server's pose is the one every other browser shows
    (the teaching gizmo: where the gripper is), sent to that client only.
    """
    from viser import _messages

    kind = type(message).__name__
    client = server.get_clients().get(client_id)
    if client is None:
        return
    if kind in DRAG_MESSAGES:
        gizmo = server.scene._handle_from_transform_controls_name.get(getattr(message, "name", None))
        if gizmo is None or gizmo._impl.removed:
            return
        owner = getattr(message, "owner", "")
        for out in (
            _messages.SetOrientationMessage(gizmo.name, tuple(float(c) for c in gizmo._impl.wxyz)),
            _messages.SetPositionMessage(gizmo.name, tuple(float(c) for c in gizmo._impl.position)),
        ):
            out.owner = owner  # the variant the browser dragged (the shared scene's: "")
            client._websock_connection.queue_message(out)
        return
    if kind != "GuiUpdateMessage":
        return
    handle = server.gui._gui_input_handle_from_uuid.get(message.uuid)
    if handle is None:
        return
    for prop in message.updates:
        if hasattr(handle._impl, prop):
            update = _messages.GuiUpdateMessage(message.uuid, {prop: getattr(handle._impl, prop)})
            client._websock_connection.queue_message(update)


def seat_html(seat: DriverSeat, cid: int) -> str:
    """The seat line for client ``cid``: whether it drives, and how to."""
    if seat.drives(cid):
        n = len(seat.clients) - 1
        others = f" ({n} other browser{'s' if n != 1 else ''} watching)" if n > 0 else ""
        return f"<div style='font-size:0.85em'>&#9654; <b>You drive the robot</b>{html.escape(others)}</div>"
    who = "another browser drives" if seat.driver is not None else "nobody drives"
    return (
        "<div style='font-size:0.85em;color:#8a5a00'>&#128065; <b>You are watching</b> "
        f"({who}): press <b>Take control</b> to drive. STOP always works.</div>"
    )
