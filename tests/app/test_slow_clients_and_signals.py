"""Hostile clients against a real server (python -m app.server): slow and stalled headers and
bodies are cut off within their deadlines, 40 stalled near-limit uploads hold a bounded amount of
memory, SIGTERM exits within the grace period with a stalled client connected, and SIGKILL of the
server leaves no sweep worker behind."""

import os
import re
import signal
import socket
import threading
import time
from pathlib import Path

import httpx
import pytest

from .server_process import uvicorn_server
from .test_sweeps_api import STRADDLE

pytestmark = [pytest.mark.server, pytest.mark.slow]

DEADLINE_S = 1.0
SLACK_S = 1.0
"""How late a cut-off may come after its deadline (s): the loop's timer plus a loaded 2-core machine."""


def connect(base: str) -> socket.socket:
    host, port = base.removeprefix("http://").split(":")
    s = socket.create_connection((host, int(port)), timeout=10)
    return s


def read_all(s: socket.socket) -> bytes:
    out = b""
    while True:
        try:
            data = s.recv(65536)
        except (ConnectionResetError, TimeoutError):
            break
        if not data:
            break
        out += data
    return out


def counter(base: str, name: str, labels: str) -> float:
    text = httpx.get(base + "/metrics", timeout=5).text
    found = re.search(rf"^{name}\{{{labels}\}} ([0-9.e+-]+)$", text, flags=re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def trickle(s: socket.socket, data: bytes, every_s: float, stop: threading.Event):
    for i in range(len(data)):
        if stop.is_set():
            return
        try:
            s.sendall(data[i:i + 1])
        except OSError:
            return
        time.sleep(every_s)


def test_slow_and_stalled_clients_are_cut_off_within_their_deadlines(tmp_path):
    with uvicorn_server(tmp_path, warm_up="false", header_timeout_s=DEADLINE_S, body_timeout_s=DEADLINE_S) as server:
        body = b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}}'
        head = (b"POST /v1/stability HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                b"Content-Length: %d\r\n\r\n" % len(body))
        cases = {
            "silent": b"",  # connects, sends nothing
            "slow headers": None,  # the request line and headers at 5 bytes/s
            "slow body": None,  # headers at once, the body at 5 bytes/s
            "stalled body": head + body[:-1],  # one byte short of its Content-Length
        }
        results, stop = {}, threading.Event()

        def client(name):
            s = connect(server.base)
            t0 = time.monotonic()
            if name == "slow headers":
                threading.Thread(target=trickle, args=(s, head + body, 0.2, stop), daemon=True).start()
            elif name == "slow body":
                s.sendall(head)
                threading.Thread(target=trickle, args=(s, body, 0.2, stop), daemon=True).start()
            elif cases[name]:
                s.sendall(cases[name])
            answer = read_all(s)
            results[name] = (time.monotonic() - t0, answer)
            s.close()

        threads = [threading.Thread(target=client, args=(name,)) for name in cases]
        for t in threads:
            t.start()
        for t in threads:
            t.join(30)
        stop.set()
        for name, (seconds, answer) in results.items():
            print(f"{name}: cut off after {seconds:.2f} s: {answer[:40]!r}")
            assert DEADLINE_S - 0.1 <= seconds <= DEADLINE_S + SLACK_S, (name, seconds)
            assert answer.startswith(b"HTTP/1.1 408 "), (name, answer[:200])
        assert set(results) == set(cases)
        assert counter(server.base, "gg_http_read_timeouts_total", 'phase="headers"') == 2
        assert counter(server.base, "gg_http_read_timeouts_total", 'phase="body"') == 2
        assert httpx.get(server.base + "/healthz", timeout=5).status_code == 200  # and it serves on


def test_forty_stalled_near_limit_uploads_hold_bounded_memory(tmp_path):
    """40 clients each announce a 16 MiB - 1 batch body, send all but its last byte, and stall. The
    body budget (here 32 MiB) admits two; the rest get 503 unread. Resident memory stays within the
    budget plus 40 MiB (the admitted bodies are held once as bytes chunks, once joined)."""
    budget = 32 << 20
    size = (16 << 20) - 1
    with uvicorn_server(tmp_path, warm_up="false", body_timeout_s=6, max_buffered_body_bytes=budget) as server:
        httpx.post(server.base + "/v1/batch/stability", json={"designs": []}, timeout=10)  # import the route's code
        base_rss = server.rss_bytes()
        peak = [base_rss]
        answers = []
        chunk = b"[" + b"0," * (1 << 19)

        def client():
            s = connect(server.base)
            s.settimeout(30)
            s.sendall(b"POST /v1/batch/stability HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      b"Content-Length: %d\r\n\r\n" % size)
            sent = 0
            try:
                while sent < size - 1:
                    n = min(len(chunk), size - 1 - sent)
                    s.sendall(chunk[:n])
                    sent += n
            except OSError:  # refused: the server closed the connection
                pass
            answers.append(read_all(s)[:12])
            s.close()

        threads = [threading.Thread(target=client) for _ in range(40)]
        for t in threads:
            t.start()
        while any(t.is_alive() for t in threads):
            peak.append(server.rss_bytes())
            time.sleep(0.05)
        after = server.rss_bytes()
    codes = sorted(a[9:12].decode() for a in answers)
    print(f"RSS before {base_rss / 2**20:.0f} MiB, peak {max(peak) / 2**20:.0f} MiB, after {after / 2**20:.0f} MiB; "
          f"answers { {c: codes.count(c) for c in set(codes)} }")
    assert len(answers) == 40 and set(codes) <= {"408", "503"} and codes.count("408") >= 1
    assert max(peak) - base_rss <= budget + (40 << 20), (base_rss, max(peak))


def test_sigterm_exits_within_the_grace_period_with_a_stalled_client(tmp_path):
    grace = 2.0
    with uvicorn_server(tmp_path, warm_up="false", shutdown_grace_s=grace, body_timeout_s=600,
                        header_timeout_s=600) as server:
        stalled = connect(server.base)  # a body that never ends, and a request line that never ends
        stalled.sendall(b"POST /v1/stability HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n\r\n{")
        half = connect(server.base)
        half.sendall(b"GET /healthz HTT")
        time.sleep(0.3)
        t0 = time.monotonic()
        server.proc.send_signal(signal.SIGTERM)
        code = server.proc.wait(timeout=grace + 10)
        took = time.monotonic() - t0
    print(f"SIGTERM with two stalled clients: exited in {took:.2f} s (grace {grace:g} s), code {code}")
    assert took <= grace + 3.0, took
    assert code in (0, -signal.SIGTERM)
    stalled.close()
    half.close()


def descendants(pid: int) -> set[int]:
    """Every process whose parent chain leads to pid (from /proc)."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a zombie has exited (nobody has reaped it yet)


def test_sigkill_of_the_server_leaves_no_worker_process(tmp_path):
    with uvicorn_server(tmp_path, warm_up="false", sweep_workers=2, sweep_chunk_runs=10) as server:
        with httpx.Client(base_url=server.base, timeout=30) as c:
            job = c.post("/v1/sweeps", json={**STRADDLE, "runs": 5000}).json()
            deadline = time.monotonic() + 120
            while c.get(f"/v1/sweeps/{job['id']}").json()["progress"]["chunks_done"] < 2:
                assert time.monotonic() < deadline
                time.sleep(0.1)
        children = descendants(server.proc.pid)
        assert len(children) >= 3, children  # two pool workers and the resource tracker
        os.kill(server.proc.pid, signal.SIGKILL)
        server.proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while any(alive(p) for p in children) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [p for p in children if alive(p)]
        print(f"SIGKILL: {len(children)} child processes, {len(left)} left after "
              f"{10 - max(0.0, deadline - time.monotonic()):.1f} s")
        assert left == [], left
