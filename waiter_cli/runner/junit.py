"""JUnit XML for CI servers (GitHub, GitLab, Jenkins): one ``<testsuite>`` per campaign,
one ``<testcase>`` per trial and one per expectation, written with ``xml.etree`` only.

The layout is that of the common "JUnit.xsd" (Ant's format as the Jenkins xunit plugin
validates it): ``<testsuites>`` holding ``<testsuite>`` elements with ``name, timestamp,
hostname, tests, failures, errors, time, package, id`` and the ``properties``,
``system-out`` and ``system-err`` elements that schema requires. A trial is named
``trial_0007``, its class is its ``configuration`` (else the campaign name), its time the
trial's wall seconds; a ``fail`` row carries ``<failure type="<failure_stage>"
message="<reason>">``, an ``error`` row ``<error ...>``. An expectation is a testcase
``expect: <text>`` of class ``<campaign>.expect`` that fails (type ``expectation``) when unmet.
"""

from __future__ import annotations

import math
import re
import socket
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from waiter_cli.runner.expectations import Check, number

_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f]")


def _text(s) -> str:
    return _CONTROL.sub("", " ".join(str(s).split()))


def _seconds(x) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return 0.0
    return x if math.isfinite(x) and x >= 0 else 0.0


@dataclass
class CampaignReport:
    """What one testsuite needs: the campaign's name, its rows, its checks and properties."""

    name: str
    rows: list[dict]
    checks: list[Check] = field(default_factory=list)
    properties: dict[str, str] = field(default_factory=dict)
    timestamp: datetime | None = None
    problem: str = ""  # the campaign could not run (or was interrupted): one <error> testcase
    problem_type: str = "bad input"  # its type: "bad input" or "interrupted"


def testsuite(rep: CampaignReport, index: int, hostname: str) -> ET.Element:
    cases, failures, errors, total = [], 0, 0, 0.0
    for r in sorted(rep.rows, key=lambda r: r["trial"]):
        conf = r.get("configuration")
        t = _seconds(r.get("wall_s"))
        total += t
        case = ET.Element("testcase", name=f"trial_{int(r['trial']):04d}",
                          classname=_text(conf) if isinstance(conf, str) and conf.strip() else rep.name,
                          time=f"{t:.3f}")
        if r["status"] in ("fail", "error"):
            reason = _text(r.get("failure_reason") or r["status"])
            tag = "failure" if r["status"] == "fail" else "error"
            el = ET.SubElement(case, tag, type=_text(r.get("failure_stage") or tag), message=reason)
            el.text = reason
            failures += r["status"] == "fail"
            errors += r["status"] == "error"
        cases.append(case)
    for c in rep.checks:
        case = ET.Element("testcase", name=_text(f"expect: {c.expectation.text}"), classname=f"{rep.name}.expect",
                          time="0.000")
        if not c.met:
            msg = _text(f"measured {number(c.measured)} ({c.note})" if c.measured is not None else c.note)
            ET.SubElement(case, "failure", type="expectation", message=msg).text = msg
            failures += 1
        cases.append(case)
    if rep.problem:
        case = ET.Element("testcase", name="campaign", classname=rep.name, time="0.000")
        msg = _text(rep.problem)
        ET.SubElement(case, "error", type=rep.problem_type, message=msg).text = msg
        errors += 1
        cases.append(case)
    stamp = (rep.timestamp or datetime.now()).strftime("%Y-%m-%dT%H:%M:%S")
    suite = ET.Element("testsuite", name=rep.name, timestamp=stamp, hostname=hostname, tests=str(len(cases)),
                       failures=str(failures), errors=str(errors), time=f"{total:.3f}", package=rep.name,
                       id=str(index))
    props = ET.SubElement(suite, "properties")
    for k, v in rep.properties.items():
        ET.SubElement(props, "property", name=_text(k), value=_text(v))
    suite.extend(cases)
    ET.SubElement(suite, "system-out").text = ""
    ET.SubElement(suite, "system-err").text = ""
    return suite


def write_junit(path: Path, reports: list[CampaignReport]) -> Path:
    """Write ``reports`` as one ``<testsuites>`` document to ``path`` (folders created)."""
    hostname = _text(socket.gethostname()) or "localhost"
    root = ET.Element("testsuites")
    for i, rep in enumerate(reports):
        root.append(testsuite(rep, i, hostname))
    ET.indent(root)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    tmp.replace(path)
    return path


def campaign_report(resolved_dict: dict, rows: list[dict], checks: list[Check]) -> CampaignReport:
    c = resolved_dict["campaign"]
    props = {"kind": c["kind"], "profile": str(c.get("profile")), "seed": str(c.get("seed")),
             "trials": str(c.get("trials")), "waiter_version": str(resolved_dict.get("waiter_version", ""))}
    return CampaignReport(c["name"], rows, checks, props)
