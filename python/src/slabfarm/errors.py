"""FarmError: the one exception the slabfarm package raises (docs/python-client.md, "Errors").

Its text is one line, as the CLI's errors are: what went wrong and where, e.g.
"master tcp://127.0.0.1:7450: no answer in 10 s", "master tcp://...: job j9: unknown job"
(the master's own message after its endpoint), "job.toml: render.subpixels = "4": must be an
integer". Plain value; thread-safe.
"""

from __future__ import annotations


class FarmError(Exception):
    """A refusal, a bad input or a master that did not answer: one line of text."""

    def __init__(self, message: str):
        # One line whatever the source: a peer's text must not break a log into two.
        super().__init__(" ".join(str(message).splitlines()))

    @property
    def message(self) -> str:
        return str(self)
