"""The web server of ``dfc live`` (aiohttp): the page, its data, and one websocket per page.

    GET /                 the page (static/index.html, live.js, live.css: no external resource)
    GET /api/info         the architecture: modules, drawable elements, parameters, world, refresh rate
    GET /api/state        the run now: step, time, state, steps/s, world counters and events, changed parameters
    GET /api/events       ?from=N: the world's events from number N on
    GET /api/diagram      ?module=PATH: the module's diagram as SVG (no module: the overview, modules collapsed)
    GET /ws               frames to the page (binary, ``dfc.live.frames.encode``, encoded by the simulation thread); commands from it (JSON):
                          {"cmd": "run"|"pause"|"reset"}, {"cmd": "step", "value": n}, {"cmd": "speed", "value": x|null},
                          {"cmd": "subscribe", "wanted": [[element, "u"|"f"], ...]}, {"cmd": "ack"} (frame drawn),
                          {"cmd": "set", "key": k, "value": v}, {"cmd": "revert"}

A page gets a frame only while fewer than ``IN_FLIGHT`` frames it was sent are not yet acknowledged
(drawn, or dropped for a newer one), so a slow page lowers its own frame rate and never builds a queue.
"""

from __future__ import annotations

import asyncio
import json
import signal
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

from aiohttp import WSMsgType, web

from dfc.live.runner import LiveRun

STATIC = Path(__file__).with_name("static")
IN_FLIGHT = 2
"""Frames a page may have on its way and not yet drawn: two hide the round trip (page -> server -> simulation
thread -> page) behind the drawing of the previous frame."""


class LiveServer:
    def __init__(self, live: LiveRun, world: str = ""):
        self.live = live
        self.world = world
        self.clients: dict[web.WebSocketResponse, int] = {}  # socket -> frames sent and not yet acknowledged
        self.loop: asyncio.AbstractEventLoop | None = None
        self.diagrams: dict[str, str] = {}
        self.work = ThreadPoolExecutor(max_workers=1, thread_name_prefix="dfc-live-work")  # compiles, diagrams

    def app(self) -> web.Application:
        app = web.Application()
        app.router.add_get("/", self.index)
        app.router.add_get("/api/info", self.info)
        app.router.add_get("/api/state", self.state)
        app.router.add_get("/api/diagram", self.diagram)
        app.router.add_get("/api/events", self.events)
        app.router.add_get("/ws", self.socket)
        app.router.add_get("/favicon.ico", self.icon)
        app.router.add_static("/static/", STATIC)
        return app

    # ------------------------------------------------------------------------------ HTTP
    async def index(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC / "index.html")

    async def icon(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC / "favicon.svg", headers={"Content-Type": "image/svg+xml"})

    async def info(self, request: web.Request) -> web.Response:
        live, arch = self.live, self.live.architecture
        modules = [{"path": path, "name": module.name, "description": getattr(module, "description", "") or ""} for path, module in arch.modules.items() if path]
        return web.json_response({
            "name": arch.name, "description": arch.description, "file": arch.file, "dt_ms": live.dt_ms, "total": live.total,
            "refresh_hz": live.refresh_hz, "speed": live.speed, "world": self.world or None, "modules": modules,
            "elements": [s.as_dict() for s in live.shown], "parameters": [p.as_dict() for p in live.tuning.table.values()],
            "changed": dict(live.tuning.changed),
        })

    async def state(self, request: web.Request) -> web.Response:
        return web.json_response(self.live.status())

    async def events(self, request: web.Request) -> web.Response:
        try:
            first = max(0, int(request.query.get("from", "0")))
        except ValueError:
            return web.Response(status=400, text="?from= takes a number")
        return web.json_response({"from": first, "resets": self.live.resets, "events": self.live.events(first)})

    async def diagram(self, request: web.Request) -> web.Response:
        module = request.query.get("module", "")
        if module and module not in self.live.architecture.modules:
            return web.Response(status=404, text=f"no module `{module}`")
        try:
            svg = await asyncio.get_running_loop().run_in_executor(self.work, self._svg, module)
        except Exception as exc:  # noqa: BLE001 - e.g. graphviz's `dot` missing: the page says so
            return web.Response(status=503, text=f"the diagram could not be drawn: {type(exc).__name__}: {exc}")
        return web.Response(text=svg, content_type="image/svg+xml")

    def _svg(self, module: str) -> str:
        from dfc.viz import diagram as diagrams

        if module not in self.diagrams:
            graph = diagrams.diagram(self.live.network, module=module, depth=None if module else 1)
            text = diagrams.svg_text(graph)
            self.diagrams[module] = text[text.index("<svg"):]
        return self.diagrams[module]

    # ------------------------------------------------------------------------------ websocket
    async def socket(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(max_msg_size=1 << 20)
        await ws.prepare(request)
        self.clients[ws] = 0
        self.live.want_frame()
        try:
            async for message in ws:
                if message.type == WSMsgType.TEXT:
                    await self._command(ws, message.data)
        finally:
            self.clients.pop(ws, None)
        return ws

    async def _command(self, ws: web.WebSocketResponse, text: str) -> None:
        try:
            data = json.loads(text)
            cmd = data.get("cmd")
            if cmd == "ack":
                self.clients[ws] = max(0, self.clients.get(ws, 1) - 1)
                self.live.want_frame()
            elif cmd == "subscribe":
                self.live.subscribe([(e, c) for e, c in data.get("wanted", [])])
            elif cmd in ("set", "revert"):
                asyncio.ensure_future(self._retune(data))
            else:
                self.live.command(str(cmd), data.get("value"))
        except (ValueError, TypeError, AttributeError) as exc:
            await ws.send_json({"type": "notice", "level": "error", "text": f"bad command {text[:80]!r}: {exc}"})

    async def _retune(self, data: dict[str, Any]) -> None:
        """Apply a parameter change on the worker thread; tell every page how it went."""
        live = self.live
        started = time.perf_counter()
        key = str(data.get("key", ""))
        try:
            if data.get("cmd") == "revert":
                await asyncio.get_running_loop().run_in_executor(self.work, live.revert_parameters)
                text = "every parameter is back to its value in the file"
            else:
                value = float(data.get("value"))
                await asyncio.get_running_loop().run_in_executor(self.work, live.set_parameter, key, value)
                parameter = live.tuning.table[key]
                text = f"{key} = {value:g}{' ' + parameter.unit if parameter.unit else ''} from step {live.sim.step_index} (compiled in {time.perf_counter() - started:.2f} s)"
            notice = {"type": "params", "level": "info", "text": text, "changed": dict(live.tuning.changed), "key": key}
        except (KeyError, ValueError, TypeError) as exc:
            notice = {"type": "params", "level": "error", "text": f"{key}: {exc.args[0] if exc.args else exc}", "changed": dict(live.tuning.changed), "key": key}
        await self._send_all(json.dumps(notice))

    async def _send_all(self, text: str) -> None:
        for ws in list(self.clients):
            if not ws.closed:
                await ws.send_str(text)

    def broadcast(self, message: bytes) -> None:
        """On the server's loop: send one frame to every page that has drawn the last one."""
        for ws in [ws for ws, sent in self.clients.items() if sent < IN_FLIGHT and not ws.closed]:
            self.clients[ws] += 1
            asyncio.ensure_future(_send(ws, message))
        if any(sent < IN_FLIGHT for sent in self.clients.values()):
            self.live.want_frame()

    def publish(self, header: dict[str, Any], message: bytes) -> None:
        """From the simulation thread: an encoded frame."""
        if self.loop is not None:
            self.loop.call_soon_threadsafe(self.broadcast, message)


async def _send(ws: web.WebSocketResponse, message: bytes) -> None:
    try:
        await ws.send_bytes(message)
    except (ConnectionError, RuntimeError):  # the page went away mid-send
        pass


def serve(server: LiveServer, host: str, port: int, ready: Callable[[str], None]) -> None:
    """Serve until SIGINT/SIGTERM; ``ready`` gets the page's address once it listens."""
    asyncio.run(_serve(server, host, port, ready))


async def _serve(server: LiveServer, host: str, port: int, ready: Callable[[str], None]) -> None:
    loop = asyncio.get_running_loop()
    stop = asyncio.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop.set)
    runner = web.AppRunner(server.app(), handle_signals=False, access_log=None)
    await runner.setup()
    try:
        site = web.TCPSite(runner, host, port)
        await site.start()
        bound = runner.addresses[0]
        server.loop = loop
        server.live.publish = server.publish
        server.live.start()
        ready(f"http://{host if ':' not in host else f'[{host}]'}:{bound[1]}/")
        await stop.wait()
    finally:
        await loop.run_in_executor(None, server.live.stop)
        for ws in list(server.clients):
            await ws.close()
        await runner.cleanup()
        server.work.shutdown(wait=False, cancel_futures=True)
