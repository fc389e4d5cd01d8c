"""The client side of Reprise's ask/tell protocol (``reprise serve``), standard library only.

The server sends samples of its search distribution; the client evaluates them (a robot's
episodes, a simulator) and answers their returns, higher is better. One JSON object per line,
every message answered by exactly one reply (see docs/api.md for the reference and a transcript)::

    from reprise_client import Server, learn

    init = {"mean": [0.0] * 8, "cov": identity(8, 0.25),
            "joints": 2, "basis_per_joint": 4, "duration_s": 1.0}
    done = learn(["reprise", "serve", "--out", "run", "--client-init"], objective, init=init)
    print(done["final_return"], done["skill"])

``learn`` is resumable: run it again with the same command after either side stopped, and it
continues at the pending iteration with the same samples. Floats travel as JSON numbers, which
Python and Reprise both read back bit-exactly, or, with ``reprise serve --encoding base64``, as
base64 of their little-endian bytes (exact too, and much faster to decode in Python).
"""

from __future__ import annotations

import base64
import binascii
import json
import subprocess
import sys
from array import array
from typing import Callable, Optional, Sequence

PROTOCOL = "reprise-asktell"
VERSION = 1


def decode_f64(text: str) -> array:
    """The base64 of little-endian f64 values (``reprise serve --encoding base64``) as an array."""
    a = array("d")
    a.frombytes(binascii.a2b_base64(text))
    if sys.byteorder != "little":
        a.byteswap()
    return a


def encode_f64(values: Sequence[float]) -> str:
    """Little-endian f64 values as base64 (what ``tell`` takes as ``returns``, too)."""
    a = array("d", values)
    if sys.byteorder != "little":
        a.byteswap()
    return base64.b64encode(a.tobytes()).decode("ascii")


def vectors(ask: dict) -> tuple:
    """An ask's samples (a list of sequences of floats) and mean (a sequence), whatever the
    encoding: lists for numbers, ``array('d')`` for base64."""
    mean = ask["mean"]
    samples = ask["samples"]
    if isinstance(mean, str):
        mean = decode_f64(mean)
        flat = decode_f64(samples)
        d = len(mean)
        samples = [flat[i:i + d] for i in range(0, len(flat), d)]
    return samples, mean


class ProtocolError(RuntimeError):
    """The server refused a message (its ``error`` reply), or the protocol broke."""


class Server:
    """A ``reprise serve`` process, spoken to over its stdin and stdout.

    ``command`` is the full command line, e.g. ``["reprise", "serve", "--out", "run",
    "--client-init"]``. The server's ``hello`` is in ``self.hello``.
    """

    def __init__(self, command: Sequence[str], stderr=None):
        self.proc = subprocess.Popen(
            list(command),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
            bufsize=1,
        )
        self.hello = self._read()
        if self.hello.get("type") != "hello":
            raise ProtocolError(f"expected hello, got {self.hello!r}")
        if (self.hello.get("protocol"), self.hello.get("version")) != (PROTOCOL, VERSION):
            raise ProtocolError(
                f"server speaks {self.hello.get('protocol')} v{self.hello.get('version')}, "
                f"this client {PROTOCOL} v{VERSION}"
            )

    def __enter__(self) -> "Server":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            status = self.proc.wait()
            raise ProtocolError(f"the server closed its output (exit status {status})")
        return json.loads(line)

    def send(self, msg: dict) -> None:
        """Send one message (no reply is read)."""
        self.proc.stdin.write(json.dumps(msg) + "\n")
        self.proc.stdin.flush()

    def request(self, msg: dict) -> dict:
        """Send one message and return the reply; an ``error`` reply raises ``ProtocolError``."""
        self.send(msg)
        reply = self._read()
        if reply.get("type") == "error":
            raise ProtocolError(reply.get("message", "error"))
        return reply

    def init(self, init: dict) -> dict:
        """Send the initial distribution and the skill's shape; the reply is the first ask."""
        return self.request({"type": "init", **init})

    def ask(self) -> dict:
        """The pending ask (the same samples however often asked), or ``done``."""
        return self.request({"type": "ask"})

    def tell(
        self,
        iteration: int,
        returns: Sequence[float],
        mean_return: float,
        failed: int = 0,
        descriptor: Optional[Sequence[Sequence[float]]] = None,
        binary: bool = False,
    ) -> dict:
        """Tell an ask's returns (as base64 with ``binary``).

        The reply is the next ask or ``done``."""
        msg = {
            "type": "tell",
            "iteration": iteration,
            "returns": encode_f64(returns) if binary else list(returns),
            "mean_return": mean_return,
        }
        if failed:
            msg["failed"] = failed
        if descriptor is not None:
            msg["descriptor"] = [list(p) for p in descriptor]
        return self.request(msg)

    def stop(self) -> dict:
        """Ask the server to stop (it stays resumable)."""
        return self.request({"type": "stop"})

    def close(self) -> int:
        """Close the server's input and wait for it; returns its exit status."""
        if self.proc.stdin and not self.proc.stdin.closed:
            self.proc.stdin.close()
        status = self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()
        return status


def learn(
    command: Sequence[str],
    objective: Callable[[list], float],
    init: Optional[dict] = None,
    descriptor: Optional[Callable[[list], Sequence[Sequence[float]]]] = None,
    max_tells: Optional[int] = None,
    on_ask: Optional[Callable[[dict], None]] = None,
    stderr=None,
) -> Optional[dict]:
    """Run the learning loop against a ``reprise serve`` started with ``command``.

    ``objective(weights) -> float`` is the return of one weight vector (a sequence of floats;
    higher is better).
    ``init`` (the fields of an ``init`` message) is sent when the server needs one.
    ``descriptor(mean)`` gives the task descriptor sent with the final tell, if any.
    ``max_tells`` stops after that many tells (as a client that goes away would); then ``None``
    is returned, else the ``done`` message.
    """
    with Server(command, stderr=stderr) as server:
        if server.hello["needs_init"]:
            if init is None:
                raise ProtocolError("the server needs an initial distribution: give init")
            msg = server.init(init)
        else:
            msg = server.ask()
        tells = 0
        while msg["type"] == "ask":
            if max_tells is not None and tells >= max_tells:
                server.stop()
                return None
            if on_ask is not None:
                on_ask(msg)
            samples, mean = vectors(msg)
            returns = [objective(x) for x in samples]
            mean_return = objective(mean)
            d = descriptor(mean) if msg["final"] and descriptor is not None else None
            binary = server.hello.get("encoding") == "base64"
            msg = server.tell(msg["iteration"], returns, mean_return, descriptor=d, binary=binary)
            tells += 1
        if msg["type"] != "done":
            raise ProtocolError(f"expected ask or done, got {msg!r}")
        return msg
