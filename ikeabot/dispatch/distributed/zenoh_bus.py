"""The Zenoh transport: peer mode on loopback (127.0.0.1 only), one key per run.

Each robot's session listens on its own TCP port on 127.0.0.1 and connects
to the others' (multicast scouting off, so nothing leaves the machine).
Messages are JSON on `ikeabot/dispatch/<run>/msg`; each robot also declares a
liveliness token `ikeabot/dispatch/<run>/alive/<robot>`, whose disappearance
(the process died and its links closed) tells the others it is gone.
"""
from __future__ import annotations

import json
import queue
from urllib.parse import quote, unquote

import zenoh


def config_for(port: int, peer_ports) -> "zenoh.Config":
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{p}" for p in peer_ports if p != port]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


class ZenohBus:
    def __init__(self, run: str, me: str, port: int, peer_ports) -> None:
        self.inbox: queue.Queue = queue.Queue()
        self.key = f"ikeabot/dispatch/{run}/msg"
        self.me = me
        self.session = zenoh.open(config_for(port, peer_ports))
        self.publisher = self.session.declare_publisher(self.key)
        self.subscriber = self.session.declare_subscriber(self.key, self._on_sample)
        alive = f"ikeabot/dispatch/{run}/alive"
        self.token = self.session.liveliness().declare_token(f"{alive}/{quote(me, safe='')}")
        self.watch = self.session.liveliness().declare_subscriber(f"{alive}/*", self._on_alive)

    def _on_sample(self, sample) -> None:
        try:
            msg = json.loads(sample.payload.to_bytes())
        except ValueError:
            return
        if msg.get("from") != self.me:
            self.inbox.put(("msg", msg))

    def _on_alive(self, sample) -> None:
        name = unquote(str(sample.key_expr).rsplit("/", 1)[-1])
        kind = "alive" if sample.kind == zenoh.SampleKind.PUT else "lost"
        self.inbox.put((kind, name))

    def send(self, msg: dict) -> None:
        self.publisher.put(json.dumps(msg))

    def close(self) -> None:
        try:
            self.session.close()
        except Exception:  # noqa: BLE001 - closing at exit
            pass
