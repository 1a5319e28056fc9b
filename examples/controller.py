#!/usr/bin/env python3
"""A task controller for ``bas-session``, in Python, over pipes (docs/protocol.md).

It plays a short story and checks every reply: ann fetches a glass from the counter and puts it
on the table, then a second actor, ``bob the 2nd`` (a name that needs quoting), walks up to her.

    python examples/controller.py                   # runs `python -m bas.cli.session`
    python examples/controller.py -v -- bas-session --render out/story

Exit status 0 when the story played as expected ("story done" is the last line), 1 with the
reason otherwise. Only the standard library is used: a controller needs nothing of bas.
"""

from __future__ import annotations

import argparse
import io
import shlex
import subprocess
import sys

PROTOCOL = 2
STEP_FRAMES = 25  # advance this many frames at a time while waiting for a callback
MAX_FRAMES = 1000  # give up waiting after this many


class StoryFailed(Exception):
    """A reply that is not what the story expects."""


def words(text: str) -> list[str]:
    """The words of a reply, quoted as the protocol quotes them (shell rules)."""
    return shlex.split(text)


class Callback:
    """``callback PROCESS ACTOR SKILL FRAME ok|failed [REASON]``; REASON is free text."""

    def __init__(self, line: str):
        lexer = shlex.shlex(io.StringIO(line), posix=True)
        lexer.whitespace_split = True
        head = [lexer.get_token() for _ in range(6)]
        if head[0] != "callback" or None in head or head[5] not in ("ok", "failed"):
            raise StoryFailed(f"not a callback line: {line!r}")
        self.process, self.actor, self.skill = int(head[1]), head[2], head[3]
        self.frame, self.ok = int(head[4]), head[5] == "ok"
        self.reason = lexer.instream.read().strip()  # the rest of the line, as written


class Session:
    """One ``bas-session`` process: :meth:`send` a command, get its events and final line."""

    def __init__(self, argv: list[str], verbose: bool = False):
        self.verbose = verbose
        self.proc = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1
        )

    def send(self, command: str) -> tuple[list[str], str]:
        """Send one line; returns (event lines, final line). The final line is the first that
        begins with the word ``ok`` or ``error``: the end of the reply."""
        if self.verbose:
            print(f"> {command}")
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()
        events = []
        while True:
            line = self.proc.stdout.readline()
            if not line:
                raise StoryFailed(f"{command!r}: bas-session ended before its final line")
            line = line.rstrip("\n")
            if self.verbose:
                print(line)
            head = line.split(" ", 1)[0]
            if head in ("ok", "error"):
                return events, line
            if head not in ("warning", "callback"):
                raise StoryFailed(f"{command!r}: unexpected line {line!r}")
            events.append(line)

    def ok(self, command: str) -> tuple[list[str], list[str]]:
        """Send a command that must succeed; returns (event lines, the words after ``ok``)."""
        events, final = self.send(command)
        if final != "ok" and not final.startswith("ok "):
            raise StoryFailed(f"{command!r} -> {final!r}, expected ok")
        return events, words(final)[1:]

    def error(self, command: str, *fragments: str) -> str:
        """Send a command that must fail with one error line naming ``fragments``."""
        events, final = self.send(command)
        if events or not final.startswith("error "):
            raise StoryFailed(f"{command!r} -> {events + [final]!r}, expected one error line")
        for f in fragments:
            if f not in final:
                raise StoryFailed(f"{command!r} -> {final!r}: the error does not name {f!r}")
        return final

    def wait_for(self, actor: str, process: int) -> tuple[Callback, int]:
        """Advance until the callback of ``process`` comes; returns it and the clock then."""
        for _ in range(MAX_FRAMES // STEP_FRAMES):
            events, (now,) = self.ok(f"advance {STEP_FRAMES}")
            for line in events:
                if line.startswith("callback "):
                    c = Callback(line)
                    if (c.actor, c.process) == (actor, process):
                        return c, int(now)
        raise StoryFailed(f"no callback for {actor!r} process {process} in {MAX_FRAMES} frames")

    def close(self) -> int:
        self.proc.stdin.close()
        return self.proc.wait(timeout=60)


def fields(ws: list[str]) -> dict[str, str]:
    """``key=value`` words as a dict."""
    return dict(w.split("=", 1) for w in ws)


def expect(cond: bool, what: str) -> None:
    if not cond:
        raise StoryFailed(what)


def start_skill(s: Session, actor: str, command: str) -> tuple[int, int | None]:
    """``skill ...`` -> (process, end frame or None when not known yet)."""
    events, ws = s.ok(command)
    expect(not events, f"{command!r}: it failed at once: {events}")
    expect(ws[:1] == ["process"], f"{command!r} -> {ws}")
    end = int(ws[3]) if ws[2:3] == ["end"] else None
    return int(ws[1]), end


def story(s: Session) -> None:
    _, ws = s.ok("version")
    expect(ws[0] == str(PROTOCOL), f"protocol {ws[0]}, this controller speaks {PROTOCOL}")
    expect(s.ok("init fps=25")[1] == ["25"], "init")
    s.error("init", "reset")  # a session is open: one error line, and it goes on
    _, (now,) = s.ok("frame")
    expect(now == "0", f"a new session is at frame {now}")

    s.ok("create prop counter counter x=2 z=0")
    s.ok("create prop glass1 glass x=1.8 z=0.1 on=counter")
    s.ok("create prop table1 table x=-1 z=2")
    s.ok("create actor ann")
    _, ws = s.ok("prop glass1")
    expect(float(fields(ws)["y"]) > 1.0, f"the glass stands on the counter: {ws}")

    # ann fetches the glass
    p, end = start_skill(s, "ann", "skill ann pick_up glass1")
    c, now = s.wait_for("ann", p)
    expect(c.ok and c.skill == "pick_up", f"pick_up: {c.reason}")
    expect(end is None or end == c.frame, f"pick_up said end {end}, ended at {c.frame}")
    expect(c.frame < now, "a callback comes with the advance that computed its frame")
    _, ws = s.ok("holding ann")
    expect("r_hand=glass1" in ws, f"ann holds {ws}")
    expect(fields(s.ok(f"process ann {p}")[1])["state"] == "ok", "the pick-up's state")

    # and serves it on the table
    p, end = start_skill(s, "ann", "skill ann put_down glass1 table1")
    c, now = s.wait_for("ann", p)
    expect(c.ok, f"put_down: {c.reason}")
    info = fields(s.ok("prop glass1")[1])
    expect(info["held_by"] == "" and abs(float(info["y"]) - 0.75) < 1e-3, f"glass: {info}")
    expect(s.ok("holding ann")[1] == [], "ann's hands are empty")

    # a second actor walks up to her
    bob = "bob the 2nd"
    s.ok(f"create actor {shlex.quote(bob)} x=-3 z=-2 facing=45")
    _, ws = s.ok("actors")
    expect(ws == ["ann", bob], f"actors: {ws}")
    p, end = start_skill(s, bob, f"skill {shlex.quote(bob)} walk_to ann")
    expect(end is None, f"a walk's end is not known when it starts, yet it said {end}")
    c, now = s.wait_for(bob, p)
    expect(c.ok and c.actor == bob, f"walk_to: {c.actor!r} {c.reason}")
    expect(s.ok(f"near {shlex.quote(bob)} ann 1.0")[1] == ["yes"], "bob is near ann")

    # a mistake costs one error line, and the session goes on
    s.error("where nobody", "nobody")
    s.error("create prop w widget", "widget")
    expect(s.ok("frame")[1] == [str(now)], "the clock did not move")
    _, (frames,) = s.ok("finish")
    expect(int(frames) == now, f"finish says {frames}, the clock was {now}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("-v", "--verbose", action="store_true", help="print the transcript")
    p.add_argument(
        "session",
        nargs=argparse.REMAINDER,
        help="the command that starts bas-session (default: this python -m bas.cli.session)",
    )
    args = p.parse_args(argv)
    command = [a for a in args.session if a != "--"] or [sys.executable, "-m", "bas.cli.session"]
    s = Session(command, args.verbose)
    try:
        story(s)
    except StoryFailed as e:
        print(f"controller.py: {e}", file=sys.stderr)
        s.proc.kill()
        return 1
    status = s.close()
    if status != 0:
        print(f"controller.py: bas-session exited with status {status}", file=sys.stderr)
        return 1
    print("story done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
