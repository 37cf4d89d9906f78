"""Hostile and broken YAML ends as one line and exit 2: alias bombs, huge and deep files,
bytes that are not text, and (fuzzed with hypothesis) random bytes and mutated shipped files
through ``waiter validate``: exit 0 or 2, never a traceback, never a hang."""

from __future__ import annotations

import signal
import time
import traceback
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from waiter_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted([*ROOT.glob("campaigns/*.yaml"), *ROOT.glob("scenarios/**/*.yaml")])  # worlds/, maps/ too
HANG_S = 10  # an example still running after this is a hang


class Hang(BaseException):  # not an Exception: nothing under test may swallow it
    pass


def validate(path: Path):
    def alarm(*_):
        raise Hang(f"waiter validate {path} ran for more than {HANG_S} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        return CliRunner().invoke(app, ["validate", str(path)])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_clean(res, text) -> None:
    """Exit 0, or exit 2 with one ``error:`` line on stderr; never a traceback."""
    tb = "".join(traceback.format_exception(res.exception)) if res.exception is not None else ""
    assert res.exit_code in (0, 2), f"exit {res.exit_code} on input:\n{text!r}\n{res.output}\n{tb}"
    if res.exit_code == 2:
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (text, res.stderr)
    assert "Traceback" not in res.output


def refused(tmp_path: Path, content: str | bytes, name: str = "x.yaml") -> str:
    """Validate ``content``; assert exit 2 within 5 s; return the one stderr line."""
    f = tmp_path / name
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    t0 = time.perf_counter()
    res = validate(f)
    assert time.perf_counter() - t0 < 5
    assert_clean(res, content)
    assert res.exit_code == 2, res.output
    return res.stderr.strip()


# ------------------------------------------------------------------ the known attacks
def laughs(levels: int = 9) -> str:
    """The "billion laughs": each level a list of nine aliases of the one before."""
    text = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
    for i in range(1, levels):
        prev, cur = chr(ord("a") + i - 1), chr(ord("a") + i)
        text += f"{cur}: &{cur} [{', '.join(['*' + prev] * 9)}]\n"
    return text


def test_a_billion_laughs_are_refused_at_once(tmp_path):
    text = laughs()
    assert len(text) < 500
    f = tmp_path / "x.yaml"
    assert refused(tmp_path, text) == f"error: {f}: YAML expands to more than 10000 nodes (aliases): refused"


def test_merge_key_laughs_and_self_reference_are_refused(tmp_path):
    text = "a0: &a0 {x: 1, y: 2, z: 3}\n" + "".join(
        f"a{i}: &a{i} {{p: *a{i - 1}, q: *a{i - 1}, r: *a{i - 1}, <<: *a{i - 1}}}\n" for i in range(1, 12))
    assert "more than 10000 nodes" in refused(tmp_path, text)
    assert "more than 10000 nodes" in refused(tmp_path, "a: &a [1, *a]\n")
    assert "more than 10000 nodes" in refused(tmp_path, "a: &a {b: *a}\n")


def test_aliases_within_the_bound_still_load(tmp_path):
    src = (ROOT / "campaigns" / "perception.yaml").read_text()
    text = src + "\nx-shared: &shared [1, 2, 3]\n"
    (tmp_path / "anchors.yaml").write_text(text)
    from waiter_cli.config.loader import read_yaml

    data, lines = read_yaml(tmp_path / "anchors.yaml")
    assert data["x-shared"] == [1, 2, 3] and lines[("x-shared",)] == len(src.splitlines()) + 2
    data, _ = read_yaml(_write(tmp_path, "four.yaml", laughs(4)))  # 9**3 + ... nodes: fine
    assert len(data["d"]) == 9 and data["d"][0][0][0] == ["lol"] * 9


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_file_over_one_mib_is_refused_unread(tmp_path):
    text = "a: " + "x" * (1 << 20) + "\n"
    f = tmp_path / "x.yaml"
    assert refused(tmp_path, text) == f"error: {f}: file of {len(text)} bytes is over the 1 MiB limit"


def test_a_flat_file_of_half_a_million_nodes_stops_early(tmp_path):
    text = "a: [" + "1," * 500_000 + "1]\n"  # under 1 MiB, but composing it all takes many seconds
    assert len(text) < 1 << 20
    assert refused(tmp_path, text).endswith("YAML has more than 10000 nodes: refused")


@pytest.mark.parametrize("text", ["[" * 10_000, "a: " + "{a: " * 5000 + "1" + "}" * 5000,
                                  "- " * 3000 + "x\n", "[" * 10_000 + "]" * 10_000],
                         ids=["brackets", "mappings", "block-sequences", "balanced"])
def test_deep_nesting_is_one_line_not_a_recursion_error(tmp_path, text):
    line = refused(tmp_path, text)
    assert "RecursionError" not in line and ("nested deeper" in line or "syntax error" in line), line


@pytest.mark.parametrize("content,expected", [
    (b"a: \xff\xfe\n", "not UTF-8 text"),
    ("a: !!int abc\n", "YAML value cannot be read"),
    ("a: !!timestamp nope\n", "YAML value cannot be read"),
    ("a: !!python/object:os.system x\n", "YAML syntax error"),
    ("? [a, b]\n: c\n", "YAML syntax error"),
    ("- just\n- a list\n", "expected a mapping"),
], ids=["bytes", "int-tag", "timestamp-tag", "python-tag", "unhashable-key", "list"])
def test_unreadable_yaml_is_one_line(tmp_path, content, expected):
    assert expected in refused(tmp_path, content)


# ------------------------------------------------------------------ the fuzzer
@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    """A folder for the fuzzed files; every shipped file validates (and the imports are warm)."""
    for f in SHIPPED:
        res = validate(f)
        assert res.exit_code == 0, res.output
    d = tmp_path_factory.mktemp("fuzz")
    for pgm in ROOT.glob("scenarios/maps/*.pgm"):  # so that a mutated map's image is there
        (d / pgm.name).write_bytes(pgm.read_bytes())
    return d


FUZZ = settings(max_examples=150, deadline=3000, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
YAML_CHARS = ":-[]{}&*!|>'\"#%@`,?<=. \t\n0123456789aeknxyz"
HOSTILE_VALUES = ["", "-1", "0", "1e309", "-.inf", ".nan", "null", "~", "[]", "{}", "[1, 2]", "{a: 1}", "yes",
                  "'x'", "abc", "9" * 30, "x" * 300, "&a 1", "*a", "!!binary abc", "2001-01-01", "|\n  text",
                  "-1e-9", "'\\0'", "/", "../../", "cafe", "!!set {a, b}", "!!omap [a: 1]", "!!float x", "1:20",
                  "0x1F", "[[[]]]", "{x: {y: {z: []}}}", "[-1, -1, -1]", "[0, 0, 0, 0]", "[.nan, 1, 2]", "1e-320",
                  "-0", "'name'", "[cafe, cafe]", "{name: x, trials: 2}"]


@st.composite
def mutated_shipped(draw) -> tuple[str, str]:
    src = draw(st.sampled_from(SHIPPED))
    lines = src.read_text().splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "char", "value", "value", "graft"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "graft":  # a line of another file (a key of another kind of file)
            other = draw(st.sampled_from(SHIPPED)).read_text().splitlines(keepends=True)
            lines.insert(i, other[draw(st.integers(0, len(other) - 1))])
        elif op == "char":
            line = lines[i]
            k = draw(st.integers(0, len(line)))
            c = draw(st.sampled_from(YAML_CHARS))
            how = draw(st.sampled_from(["replace", "insert", "delete"]))
            cut = k + 1 if how != "insert" else k
            lines[i] = line[:k] + ("" if how == "delete" else c) + line[cut:]
        elif ": " in lines[i]:  # a value replaced by one of another type or out of range
            key = lines[i].split(": ", 1)[0]
            lines[i] = f"{key}: {draw(st.sampled_from(HOSTILE_VALUES))}\n"
    return src.name, "".join(lines)


@FUZZ
@given(content=st.one_of(st.binary(max_size=400), st.text(YAML_CHARS, max_size=300).map(str.encode)))
def test_fuzz_random_bytes_give_exit_0_or_2(fuzz_dir, content):
    f = fuzz_dir / "random.yaml"
    f.write_bytes(content)
    assert_clean(validate(f), content)


@settings(FUZZ, max_examples=300)
@given(case=mutated_shipped())
def test_fuzz_mutated_shipped_yaml_gives_exit_0_or_2(fuzz_dir, case):
    name, text = case
    f = fuzz_dir / name
    f.write_text(text)
    assert_clean(validate(f), text)
