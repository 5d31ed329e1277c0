"""``scomp live``'s machine API, in-process: the aiohttp app of tb/live/server.py on an
ephemeral 127.0.0.1 port (aiohttp's test server), a LiveRun of the demo on the ISS engine."""
from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path

import pytest

from tests.system.live_rig import live_run

pytest.importorskip("aiohttp")
from aiohttp.test_utils import TestClient, TestServer  # noqa: E402

from tb.live.server import make_app  # noqa: E402

FIELDS = ("t_s", "x_cm", "y_cm", "heading_deg", "lcd", "hex", "ledr", "ledg", "switches", "keys",
          "outcome", "section")


def serve(tmp_path: Path, body, **kw) -> None:
    """Run ``await body(client, live)`` against a served LiveRun; the run stopped after."""
    live = live_run(tmp_path, **kw)

    async def main() -> None:
        async with TestClient(TestServer(make_app(live), host="127.0.0.1", port=0)) as client:
            live.start()
            try:
                await body(client, live)
            finally:
                await asyncio.get_running_loop().run_in_executor(None, live.stop, 30.0)
    asyncio.run(main())


async def state(client) -> dict:
    r = await client.get("/api/state")
    assert r.status == 200
    return await r.json()


async def until(client, cond, timeout: float = 20.0, what: str = "a state"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        s = await state(client)
        if cond(s):
            return s
        await asyncio.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}; last state {s}")


async def post(client, url: str, body) -> tuple[int, dict]:
    r = await client.post(url, data=body if isinstance(body, str) else json.dumps(body))
    return r.status, await r.json()


def test_state_inputs_and_bad_input(tmp_path: Path):
    async def body(client, live):
        s = await until(client, lambda s: s.get("t_s", 0) > 0.2, what="the run to start")
        for f in FIELDS:
            assert f in s, f
        assert s["keys"] == 0b1111 and s["switches"] == 0x0018 and s["outcome"] is None
        assert s["lcd"][0].strip() == "RDY!"            # the firmware's ready prompt
        # a key down reaches the board at the next step, its release too
        assert (await post(client, "/api/input", {"key": 3, "down": True}))[0] == 200
        s = await until(client, lambda s: s["keys"] == 0b0111, what="KEY3 down on the board")
        assert (await post(client, "/api/input", {"key": 3, "down": False}))[0] == 200
        await until(client, lambda s: s["keys"] == 0b1111, what="KEY3 released")
        assert (await post(client, "/api/input", {"switches": 0x20418}))[0] == 200
        await until(client, lambda s: s["switches"] == 0x20418, what="the switches")
        # bad input: 400 with a message, and the run goes on
        bad = [("/api/input", "not json"), ("/api/input", [1, 2]), ("/api/input", {"key": 4, "down": True}),
               ("/api/input", {"key": 1}), ("/api/input", {"key": 1, "down": "yes"}),
               ("/api/input", {"switches": 0x40000}), ("/api/input", {"switches": -1}),
               ("/api/input", {"switches": True}), ("/api/input", {"switches": 1.5}), ("/api/input", {}),
               ("/api/input", {"keys": 3}), ("/api/control", {"action": "jump"}), ("/api/control", {}),
               ("/api/control", "[]"), ("/api/control", {"action": "speed", "speed": 1000}),
               ("/api/control", {"action": "speed", "speed": "fast"}),
               ("/api/control", {"action": "place", "x_cm": 10, "y_cm": 10}),   # not paused
               ("/api/control", {"action": "firmware", "name": "x.asm"})]
        for url, b in bad:
            st, j = await post(client, url, b)
            assert st == 400 and isinstance(j.get("error"), str) and j["error"], (url, b, st, j)
        t = (await state(client))["t_s"]
        await until(client, lambda s, t=t: s["t_s"] > t + 0.2, what="the run to go on after bad input")
    serve(tmp_path, body)


def test_pause_resume_restart_speed_place(tmp_path: Path):
    async def body(client, live):
        await until(client, lambda s: s["t_s"] > 0.3, what="the run to start")
        assert (await post(client, "/api/control", {"action": "pause"}))[0] == 200
        s = await until(client, lambda s: s["paused"], what="paused")
        await asyncio.sleep(0.3)
        t = (await state(client))["t_s"]
        await asyncio.sleep(0.3)
        assert (await state(client))["t_s"] == t           # paused: the time stands
        # placing while paused moves the robot; into a wall is refused
        st, j = await post(client, "/api/control", {"action": "place", "x_cm": 60.0, "y_cm": 274.0,
                                                    "heading_deg": 10.0})
        assert st == 200, j
        s = await state(client)
        assert (s["x_cm"], s["y_cm"], s["heading_deg"]) == (60.0, 274.0, 10.0)
        st, j = await post(client, "/api/control", {"action": "place", "x_cm": 60.0, "y_cm": 244.0})
        assert st == 400 and "wall" in j["error"]
        assert (await post(client, "/api/control", {"action": "resume"}))[0] == 200
        await until(client, lambda s: not s["paused"] and s["t_s"] > t + 0.2, what="resumed")
        # real time at x1, about 4x at x4: never faster than asked; slower only when the
        # engine says it is behind (a loaded machine)
        for speed, lo, hi in ((1.0, 0.6, 1.35), (4.0, 2.8, 5.4)):
            assert (await post(client, "/api/control", {"action": "speed", "speed": speed}))[0] == 200
            await asyncio.sleep(0.2)
            t0, w0 = (await state(client))["t_s"], time.monotonic()
            await asyncio.sleep(1.0)
            s = await state(client)
            rate = (s["t_s"] - t0) / (time.monotonic() - w0)
            assert rate < hi, (speed, rate)
            assert rate > lo or s["behind_s"] > 0.1, (speed, rate, s["behind_s"])
        # restart: a new attempt from the start pose at t = 0
        a = (await state(client))["attempt"]
        assert (await post(client, "/api/control", {"action": "restart"}))[0] == 200
        s = await until(client, lambda s: s["attempt"] == a + 1, what="the next attempt")
        assert s["t_s"] < 1.5 and abs(s["x_cm"] - 15.0) < 0.5 and abs(s["y_cm"] - 274.0) < 0.5
    serve(tmp_path, body, speed=1.0)


async def start_robot(client) -> None:
    """KEY3 then KEY2, as the firmware asks, and wait until the robot moves."""
    for k in (3, 2):
        t = (await state(client))["t_s"]
        await post(client, "/api/input", {"key": k, "down": True})
        await until(client, lambda s, t=t: s["t_s"] > t + 0.2, what=f"KEY{k} held")
        await post(client, "/api/input", {"key": k, "down": False})
        await until(client, lambda s: s["keys"] == 0b1111, what=f"KEY{k} released")
    await until(client, lambda s: s["x_cm"] > 17.0, what="the robot to move")


def test_behind_is_reported(tmp_path: Path, monkeypatch):
    """An engine that cannot keep up with x100 is not waited for: the state says how far behind
    it is.  Whether the ISS itself keeps up depends on the machine (one CI machine ran it at
    x56 and the course ended before it was 0.5 s behind), so at x100 each plant step here
    also sleeps 50 us, which holds it below x20 on any machine."""
    from tb.live.session import LiveSession
    take = LiveSession._take

    def slow_take(self, t, keys, sw):
        if self.control.speed > 50:
            time.sleep(50e-6)
        take(self, t, keys, sw)
    monkeypatch.setattr(LiveSession, "_take", slow_take)

    async def body(client, live):
        await start_robot(client)
        assert (await post(client, "/api/control", {"action": "speed", "speed": 100}))[0] == 200
        s = await until(client, lambda s: s["behind_s"] > 0.5, timeout=30, what="behind > 0.5 s")
        assert 0 < s["rate"] < 100 and s["outcome"] is None
    serve(tmp_path, body, speed=4.0)


def test_stream_two_tabs_and_a_closed_one(tmp_path: Path):
    """The WebSocket pushes >= 20 states a second to each tab; closing one (with a key
    held) neither stops the run nor leaves the key down."""
    async def body(client, live):
        a = await client.ws_connect("/api/stream")
        b = await client.ws_connect("/api/stream")
        hello = await a.receive_json()
        assert hello["type"] == "hello" and hello["info"]["course"] == "demo"
        assert (await b.receive_json())["type"] == "hello"
        await a.send_json({"type": "input", "key": 1, "down": True})
        t0, n, last = time.monotonic(), 0, None
        while time.monotonic() - t0 < 1.0:
            m = await a.receive_json(timeout=2)
            if m["type"] == "state":
                n += 1
                last = m
        assert n >= 20, f"{n} states in 1 s"
        for f in FIELDS:
            assert f in last
        assert last["keys"] == 0b1101                # KEY1 held by tab a
        mb = await b.receive_json(timeout=2)
        assert mb["type"] in ("state", "ok")
        await a.close()                              # tab a closes with KEY1 down
        t = (await state(client))["t_s"]
        await until(client, lambda s: s["keys"] == 0b1111, what="KEY1 released with its tab")
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:           # tab b (its queue read up) still sees the run go on
            m = await b.receive_json(timeout=2)
            if m["type"] == "state" and m["t_s"] > t + 0.1:
                break
        else:
            raise AssertionError("tab b saw the run stop when tab a closed")
        # the stream carries the trail: all of it from the start for a new tab
        c = await client.ws_connect("/api/stream")
        await c.receive_json()
        m = await c.receive_json(timeout=2)
        assert m["path_reset"] and len(m["path"]) >= m["path_n"] - 5 > 10
        await b.close()
        await c.close()
    serve(tmp_path, body)


def test_firmware_upload(tmp_path: Path):
    """An upload is assembled on the server: its errors come back with their lines; a good
    one restarts the run with it."""
    async def body(client, live):
        await until(client, lambda s: s["t_s"] > 0.1, what="the run to start")
        st, j = await post(client, "/api/control", {"action": "firmware", "name": "mine.asm",
                                                    "source": "ORG 0\nLOAD Nowhere\nFOO 3\nJUMP 0\n"})
        assert st == 400 and "mine.asm" in j["error"]
        lines = sorted(e["line"] for e in j["errors"])
        assert lines == [2, 3], j
        assert (await state(client))["firmware"] == "firmware/wallfollow.asm"      # unchanged
        src = "; board: course\nORG 0\nLOADI 5\nOUT &H04\nLoop: JUMP Loop\n"
        st, j = await post(client, "/api/control", {"action": "firmware", "name": "../five.asm", "source": src})
        assert st == 200, j
        s = await until(client, lambda s: s["attempt"] == 2 and s["t_s"] > 0.1, what="the new firmware's run")
        assert s["firmware"].endswith("firmware/five.asm") and s["board"] == "course"
        assert (live.out_dir / "firmware" / "five.asm").read_text() == src
    serve(tmp_path, body)


def test_the_clock_holds_for_the_first_input(tmp_path: Path):
    """With hold_at_s (scomp live's default, 1 s) the attempt waits there for the page's first
    input, so a person has time to find KEY3 before the stall rule could end the run."""
    async def body(client, live):
        s = await until(client, lambda s: s["waiting"], what="the hold")
        assert s["t_s"] == 1.0 and not s["paused"] and s["lcd"][0].strip() == "RDY!"
        await asyncio.sleep(0.5)
        assert (await state(client))["t_s"] == 1.0
        assert (await post(client, "/api/input", {"key": 3, "down": True}))[0] == 200
        s = await until(client, lambda s: s["t_s"] > 1.2 and s["keys"] == 0b0111, what="the clock to go on")
        assert not s["waiting"]
        await post(client, "/api/input", {"key": 3, "down": False})
        # a restart holds again; resume lets it go too
        await post(client, "/api/control", {"action": "restart"})
        await until(client, lambda s: s["attempt"] == 2 and s["waiting"], what="the hold of attempt 2")
        await post(client, "/api/control", {"action": "resume"})
        await until(client, lambda s: s["t_s"] > 1.2, what="resume to end the hold")
    serve(tmp_path, body, hold_at_s=1.0, speed=4.0)


def test_key0_resets_the_board(tmp_path: Path):
    """KEY0 is a key like the others and SCOMP's reset: held, the wheels are commanded to
    stop; released, the firmware starts again and waits for KEY3/KEY2 (RDY!)."""
    async def body(client, live):
        await start_robot(client)
        await until(client, lambda s: s["lvelcmd"] != 0, what="the wheels commanded")
        assert (await post(client, "/api/input", {"key": 0, "down": True}))[0] == 200
        s = await until(client, lambda s: s["keys"] == 0b1110 and s["lvelcmd"] == 0 and s["rvelcmd"] == 0,
                        what="the reset held")
        t = s["t_s"]
        await until(client, lambda s: s["t_s"] > t + 0.3, what="time in reset")
        assert (await post(client, "/api/input", {"key": 0, "down": False}))[0] == 200
        await until(client, lambda s: s["keys"] == 0b1111, what="KEY0 released")
        await asyncio.sleep(1.0)
        s = await state(client)
        assert s["lvelcmd"] == 0 and s["rvelcmd"] == 0 and s["lcd"][0].strip() == "RDY!" and s["outcome"] is None
    serve(tmp_path, body, speed=4.0)


def test_bad_bytes_and_parked_changes(tmp_path: Path):
    """Bytes that are not UTF-8 get a 400; a speed change while paused shows at once."""
    async def body(client, live):
        r = await client.post("/api/input", data=b"\xff\xfe{")
        assert r.status == 400 and "error" in await r.json()
        await post(client, "/api/control", {"action": "pause"})
        await until(client, lambda s: s["paused"], what="paused")
        await post(client, "/api/control", {"action": "speed", "speed": 0.25})
        assert (await state(client))["speed"] == 0.25
    serve(tmp_path, body)
