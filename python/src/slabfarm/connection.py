"""Connection: one ZeroMQ DEALER to a slabfarm master, speaking docs/protocol.md's frames —
[one serialized slabfarm.v1.Envelope] [raw payload frames described by Envelope.payload] — as
client/src/farm_client.cpp does (the C++ FarmClient's Impl, in Python).

- Socket options as proto's configureSocket: ZMQ_MAXMSGSIZE 512 MiB, high-water marks 100,
  linger 0; sends block at most the timeout (a full queue paces a blob upload); a master that
  went away is dialled again after 0.1 s, doubling to 2 s.
- Every request gets its own request_id; a reply is the message that echoes it (or, with id
  0, carries the expected body). Anything else that arrives is skipped: a late answer to an
  earlier request, a malformed message (decode's checks: protocol version, payload count and
  sizes).
- `request` sends once (submit, cancel: sent twice they could act twice); `request_following`
  sends again on the resend schedule (0.1 s, doubling to 2 s) while unanswered, for requests
  that change nothing (status, workers), so a master restarted meanwhile answers a copy
  (docs/client-reconnect.md). Both give up after the timeout: "no answer in 10 s".
- An ErrorReply is a FarmError with the master's message after its endpoint.

Ownership: owns its ZeroMQ context and socket (closed by close()). Thread contract: one thread
at a time, as any ZeroMQ socket.
"""

from __future__ import annotations

import time
from typing import Callable, Iterable, Optional

import zmq

from .curve_keys import ClientKeys
from .errors import FarmError
from .v1 import farm_pb2 as pb

PROTOCOL_VERSION = 1
MAX_FRAME_BYTES = 512 << 20
MAX_HEADER_BYTES = 64 << 10
HIGH_WATER_MARK = 100
RESEND_FIRST = 0.1  # seconds: the first resend of an unanswered request, and the first redial
RESEND_MAX = 2.0    # the delays double up to this


def seconds_text(seconds: float) -> str:
    return f"{seconds:g} s" if float(seconds).is_integer() else f"{seconds:.1f} s"


class Connection:
    def __init__(self, endpoint: str, timeout: float, keys: Optional[ClientKeys]):
        self.endpoint = endpoint
        self.timeout = float(timeout)
        self.keyed = keys is not None
        self._next_id = 1
        self._context = zmq.Context(1)
        self._socket = self._context.socket(zmq.DEALER)
        s = self._socket
        s.setsockopt(zmq.MAXMSGSIZE, MAX_FRAME_BYTES)
        s.setsockopt(zmq.SNDHWM, HIGH_WATER_MARK)
        s.setsockopt(zmq.RCVHWM, HIGH_WATER_MARK)
        s.setsockopt(zmq.LINGER, 0)
        s.setsockopt(zmq.SNDTIMEO, int(min(self.timeout * 1000, 2**31 - 1)))
        s.setsockopt(zmq.RECONNECT_IVL, int(RESEND_FIRST * 1000))
        s.setsockopt(zmq.RECONNECT_IVL_MAX, int(RESEND_MAX * 1000))
        try:
            if keys is not None:
                s.curve_serverkey = keys.master_public.encode("ascii")
                s.curve_publickey = keys.public.encode("ascii")
                s.curve_secretkey = keys.secret.encode("ascii")
            s.connect(endpoint)
        except zmq.ZMQError as e:
            self.close()
            raise FarmError(f"master {endpoint}: not an endpoint ZeroMQ can connect to ({e}); "
                            "write tcp://HOST:PORT") from None

    def close(self) -> None:
        self._socket.close(0)
        self._context.term()

    # ---- errors

    def fail(self, message: str) -> FarmError:
        return FarmError(f"master {self.endpoint}: {message}")

    def no_answer(self, waited: Optional[float] = None) -> FarmError:
        waited = self.timeout if waited is None else waited
        note = ": the master may have refused this key" if self.keyed else ""
        return self.fail(f"no answer in {seconds_text(waited)}{note}")

    # ---- frames

    @property
    def next_request_id(self) -> int:
        return self._next_id

    def send(self, envelope: pb.Envelope, payload: Iterable[tuple[int, bytes]] = ()) -> int:
        """Sends one message: the envelope (its protocol version, a fresh request id and one
        description per payload frame set here) and the (kind, bytes) payload frames. Returns
        the request id."""
        request_id = self._next_id
        self._next_id += 1
        envelope.protocol_version = PROTOCOL_VERSION
        envelope.request_id = request_id
        del envelope.payload[:]
        frames = []
        for kind, data in payload:
            envelope.payload.add(kind=kind, size=len(data))
            frames.append(data)
        try:
            self._socket.send_multipart([envelope.SerializeToString(), *frames], copy=len(frames) == 0)
        except zmq.Again:
            raise self.no_answer() from None  # SNDTIMEO: the master takes no messages
        except zmq.ZMQError as e:
            raise self.fail(f"send: {e}") from None
        return request_id

    def receive(self, until: float) -> Optional[pb.Envelope]:
        """The next well-formed message's envelope, or None when none arrived by `until`
        (time.monotonic()). Replies to clients carry no payload frames, so only the header is
        kept."""
        while True:
            left = until - time.monotonic()
            if self._socket.poll(max(0, int(left * 1000)), zmq.POLLIN) == 0:
                if time.monotonic() >= until:
                    return None
                continue
            frames = self._socket.recv_multipart()
            envelope = decode(frames)
            if envelope is not None:
                return envelope

    def first_matching(self, matches: Callable[[pb.Envelope], bool], until: float) -> pb.Envelope:
        """The first message for which `matches` holds; none by `until` is "no answer"."""
        while True:
            e = self.receive(until)
            if e is None:
                raise self.no_answer()
            if matches(e):
                return e

    def reply(self, request_ids: range, expected: str, until: float) -> pb.Envelope:
        """The reply to one of `request_ids` whose body is `expected` (or an error: raised)."""
        def ours(e: pb.Envelope) -> bool:
            body = e.WhichOneof("body")
            return body in (expected, "error") and (e.request_id in request_ids or (e.request_id == 0 and body == expected))

        e = self.first_matching(ours, until)
        if e.WhichOneof("body") == "error":
            raise self.fail(e.error.message)
        return e

    def request(self, envelope: pb.Envelope, expected: str, payload: Iterable[tuple[int, bytes]] = ()) -> pb.Envelope:
        request_id = self.send(envelope, payload)
        return self.reply(range(request_id, request_id + 1), expected, time.monotonic() + self.timeout)

    def request_following(self, envelope: pb.Envelope, expected: str, give_up_after: Optional[float] = None) -> pb.Envelope:
        give_up_after = self.timeout if give_up_after is None else give_up_after
        start = time.monotonic()
        first = last = 0
        delay = RESEND_FIRST
        next_send = start
        while True:
            now = time.monotonic()
            if now >= start + give_up_after:
                raise self.no_answer(give_up_after)
            if now >= next_send:
                copy = pb.Envelope()
                copy.CopyFrom(envelope)
                last = self.send(copy)
                first = first or last
                next_send = now + delay
                delay = min(delay * 2, RESEND_MAX)
            e = self.receive(min(next_send, start + give_up_after))
            if e is None:
                continue
            body = e.WhichOneof("body")
            if first <= e.request_id <= last or (e.request_id == 0 and body == expected):
                if body == "error":
                    raise self.fail(e.error.message)
                if body == expected:
                    return e


def decode(frames: list[bytes]) -> Optional[pb.Envelope]:
    """The envelope of a well-formed message, or None: the checks of proto's decode() that a
    client needs (sizes, the protocol version, a body, one description per payload frame)."""
    if not frames or not frames[0] or len(frames[0]) > MAX_HEADER_BYTES:
        return None
    envelope = pb.Envelope()
    try:
        envelope.ParseFromString(frames[0])
    except Exception:  # protobuf's DecodeError; any unparsable header is skipped alike
        return None
    if envelope.protocol_version != PROTOCOL_VERSION or envelope.WhichOneof("body") is None:
        return None
    payload = frames[1:]
    if len(envelope.payload) != len(payload):
        return None
    if any(d.size != len(f) for d, f in zip(envelope.payload, payload)):
        return None
    return envelope
