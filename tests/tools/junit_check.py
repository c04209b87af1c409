#!/usr/bin/env python3
"""Parses a JUnit XML report with xml.etree (as a CI system would) and
prints what a test compares: the suite's counts, then one line per
testcase, "classname name PASS" or "classname name FAIL: message".
Exit 1 (and the parser's error) when the file is no well-formed XML or
its counts disagree with its testcases."""
import sys
import xml.etree.ElementTree as ET

try:
    root = ET.parse(sys.argv[1]).getroot()
except ET.ParseError as e:
    print("not XML:", e)
    sys.exit(1)
suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
for suite in suites:
    cases = suite.findall("testcase")
    failed = sum(1 for c in cases if c.find("failure") is not None)
    if int(suite.get("tests")) != len(cases) or int(suite.get("failures")) != failed:
        print("counts disagree:", suite.attrib, len(cases), failed)
        sys.exit(1)
    print("suite %s tests=%s failures=%s" % (suite.get("name"), suite.get("tests"), suite.get("failures")))
    for c in cases:
        f = c.find("failure")
        state = "PASS" if f is None else "FAIL: " + f.get("message")
        print("%s %s %s" % (c.get("classname"), c.get("name"), state))
