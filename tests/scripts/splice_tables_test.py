#!/usr/bin/env python3
"""scripts/splice_tables.py on hand-made pages: marked tables replaced by
their files' (a whole table, the N-th, rows and columns picked), the rest
kept byte for byte, and bad markers refused naming page and line without
writing."""

import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import splice_tables as st  # noqa: E402

SOURCE = """Made by a command.

| A | B | C |
|---|---:|---:|
| x | 1 | 2 |
| y | 3 | 4 |
| z | 5 | 6 |

Second:

| K | V |
|---|---:|
| k | 9 |
"""


class SpliceTablesTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)
        self.source = os.path.join(self.dir.name, "table.md")
        with open(self.source, "w") as f:
            f.write(SOURCE)
        self.page = os.path.join(self.dir.name, "page.md")

    def splice(self, text):
        with open(self.page, "w") as f:
            f.write(text)
        changed = st.splice(self.page)
        with open(self.page) as f:
            return changed, f.read()

    def refused(self, text):
        with open(self.page, "w") as f:
            f.write(text)
        with self.assertRaises(SystemExit) as e:
            st.splice(self.page)
        with open(self.page) as f:
            self.assertEqual(f.read(), text)  # not written
        return str(e.exception.code)

    def test_marked_tables_are_replaced_and_the_rest_kept(self):
        old = "| A | B | C |\n|---|---:|---:|\n| x | 0 | 0 |\n"
        text = (f"# Page\n\nProse 1.\n\n<!-- table: {self.source} -->\n{old}\nProse 2.\n\n"
                f"{old}\n<!-- table: {self.source} table=2 -->\n| K |\n|---|\n| old |\n"
                f"\n<!-- table: {self.source} rows=2-3 columns=1,3 -->\n| A | C |\n")
        changed, out = self.splice(text)
        self.assertTrue(changed)
        self.assertEqual(out, (
            f"# Page\n\nProse 1.\n\n<!-- table: {self.source} -->\n"
            "| A | B | C |\n|---|---:|---:|\n| x | 1 | 2 |\n| y | 3 | 4 |\n| z | 5 | 6 |\n"
            f"\nProse 2.\n\n{old}\n"  # an unmarked table is left alone
            f"<!-- table: {self.source} table=2 -->\n| K | V |\n|---|---:|\n| k | 9 |\n"
            f"\n<!-- table: {self.source} rows=2-3 columns=1,3 -->\n"
            "| A | C |\n|---|---:|\n| y | 4 |\n| z | 6 |\n"))
        # Spliced again: nothing to change, nothing written.
        self.assertEqual(self.splice(out), (False, out))

    def test_bad_markers_are_named_and_nothing_is_written(self):
        table = "| A |\n|---|\n| x |\n"
        self.assertIn("page.md:1: no/such.md: no such file",
                      self.refused(f"<!-- table: no/such.md -->\n{table}"))
        self.assertIn("page.md:2: table=3: ", self.refused(
            f"text\n<!-- table: {self.source} table=3 -->\n{table}"))
        self.assertIn("rows=2-9 is not a range within the table's 3 rows",
                      self.refused(f"<!-- table: {self.source} rows=2-9 -->\n{table}"))
        self.assertIn("columns=1,4: the table has 3 columns",
                      self.refused(f"<!-- table: {self.source} columns=1,4 -->\n{table}"))
        self.assertIn("unknown option sort",
                      self.refused(f"<!-- table: {self.source} sort=1 -->\n{table}"))
        self.assertIn("page.md:1: the marker is not followed by a table",
                      self.refused(f"<!-- table: {self.source} -->\n\n{table}"))


if __name__ == "__main__":
    unittest.main()
