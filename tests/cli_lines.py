"""The check every refused command must pass: exit status 2 and one line, no traceback."""

from typer.testing import CliRunner

from pianohand.cli import app

runner = CliRunner()


def one_line(args, *words) -> str:
    """Run ``pianohand ARGS``: it must exit 2 with one line, "error: ...", holding each of
    ``words``, and no traceback; that line."""
    r = runner.invoke(app, [str(a) for a in args])
    lines = [line for line in r.output.splitlines() if line.strip()]
    assert r.exit_code == 2 and "Traceback" not in r.output, r.output
    assert len(lines) == 1 and lines[0].startswith("error: "), r.output
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]
