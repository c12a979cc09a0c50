"""Progress: on a terminal one line redrawn in place (bar, done/total, rate,
ETA); otherwise plain lines, at most every interval and at the end."""

import io

from drake_vs.campaigns import Progress


class FakeTty(io.StringIO):
    def isatty(self):
        return True


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_terminal_redraws_one_line_with_bar_rate_and_eta():
    stream, clock = FakeTty(), Clock()
    progress = Progress(100, stream=stream, clock=clock)
    assert progress.tty
    clock.t = 10.0
    progress.update(25)  # 2.5 runs/s; 75 left: 30 s.
    clock.t = 20.0
    progress.update(25)
    progress.close()
    text = stream.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")
    frames = text.rstrip("\n").split("\r")[1:]
    assert len(frames) == 2
    assert frames[0].startswith("[" + "#" * 7 + ".")
    assert "25/100 runs" in frames[0] and "2.5 runs/s" in frames[0]
    assert "ETA 0:30" in frames[0]
    assert "50/100 runs" in frames[1] and "ETA 0:20" in frames[1]


def test_a_pipe_gets_plain_lines_every_interval_and_at_the_end():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(10, stream=stream, clock=clock, interval_s=5.0)
    assert not progress.tty
    for t in range(1, 11):  # One run a second.
        clock.t = float(t)
        progress.update(1)
    progress.close()
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue() and "[" not in stream.getvalue()
    # The first update, then every 5 s, then the last.
    assert [line.split()[0] for line in lines] == ["1/10", "6/10", "10/10"]
    assert lines[-1] == "10/10 runs, 1 runs/s, ETA 0:00"


def test_a_resumed_campaign_rates_only_this_sessions_runs():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(100, already=90, stream=stream, clock=clock)
    clock.t = 2.0
    progress.update(4)
    assert "94/100 runs, 2 runs/s, ETA 0:03" in stream.getvalue()
