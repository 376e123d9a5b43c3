#!/usr/bin/env python3
"""Unit tests of scripts/longest_functions.py: the brace scanner on a fixture C++ file (lambdas,
nested braces, braces in strings, comments and preprocessor lines, constructors with initializer
lists) and the command line (ordering, --max-lines exit status)."""

import contextlib
import io
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import longest_functions  # noqa: E402

FIXTURE = os.path.join(HERE, "fixtures", "longest_functions_fixture.cc")


def scan(text):
    return {(name, line): length for line, name, length in longest_functions.scan_functions(text)}


def run_cli(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = longest_functions.main(args)
    return rc, out.getvalue(), err.getvalue()


class ScannerTest(unittest.TestCase):
    def test_fixture_functions(self):
        with open(FIXTURE) as f:
            found = scan(f.read())
        expected = {
            ("Plain", 20): 3,
            ("Strings", 26): 8,          # braces in "...", '{', R"raw(...)raw", escaped quotes
            ("WithLambdas", 35): 13,     # lambdas and a local class belong to the function
            ("Widget", 51): 8,           # constructor: initializer list with a braced member, "{" string
            ("~Widget", 59): 1,
            ("Sum", 60): 1,
            ("operator()", 61): 3,
            ("Twice", 72): 3,
            ("Trailing", 76): 3,         # trailing return type, digit separator 1'000
            ("Widget2", 80): 1,
            ("Widget::Equals", 84): 4,   # name on the first line of a two-line parameter list
            ("TEST(Suite, Name)", 89): 3,
        }
        self.assertEqual(found, expected)

    def test_not_functions(self):
        text = ("namespace a {\nenum class E { kA, kB };\nconst int k[] = {1, {2}};\n"
                "struct S { int x{1}; int y = {2}; };\nconst auto f = [](int x) { return x; };\n"
                "extern \"C\" { int g(int); }\n}  // namespace a\n")
        self.assertEqual(scan(text), {})

    def test_blanking_keeps_lines_and_length(self):
        text = 'a = "x{\\"}"; // }\n/* {\n} */ b = \'}\';\n#define X {\nc;'
        blanked = longest_functions.blank_comments_and_literals(text)
        self.assertEqual(len(blanked), len(text))
        self.assertEqual(blanked.count("\n"), text.count("\n"))
        self.assertNotIn("{", blanked)
        self.assertNotIn("}", blanked)
        self.assertIn("c;", blanked)

    def test_unbalanced_braces_do_not_crash(self):
        self.assertEqual(scan("int F() {\n  return 1;\n"), {})
        self.assertEqual(scan("}\n}\nint G() { return 2; }\n"), {("G", 3): 1})


class CommandLineTest(unittest.TestCase):
    def test_longest_first_and_exit_status(self):
        rc, out, err = run_cli(["--max-lines", "8", "--top", "0", FIXTURE])
        self.assertEqual(rc, 1, err)
        lines = out.splitlines()
        self.assertEqual(len(lines), 12)
        self.assertTrue(lines[0].endswith(":35  13  WithLambdas"), lines[0])
        lengths = [int(l.split()[1]) for l in lines]
        self.assertEqual(lengths, sorted(lengths, reverse=True))
        self.assertIn("1 function(s) longer than 8 lines", err)

        rc, out, _ = run_cli(["--max-lines", "13", "--top", "2", FIXTURE])
        self.assertEqual(rc, 0)
        self.assertEqual(len(out.splitlines()), 2)

    def test_folder_and_missing_path(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "a.cc"), "w") as f:
                f.write("int A() {\n\n\n\n}\n")
            with open(os.path.join(d, "notes.txt"), "w") as f:
                f.write("int B() {\n\n\n\n\n\n\n}\n")
            rc, out, _ = run_cli(["--max-lines", "4", d])
            self.assertEqual(rc, 1)
            self.assertEqual(out.split(), [os.path.join(d, "a.cc") + ":1", "5", "A"])
            rc, _, err = run_cli([os.path.join(d, "missing")])
            self.assertEqual(rc, 2)
            self.assertIn("no such file", err)


if __name__ == "__main__":
    unittest.main()
