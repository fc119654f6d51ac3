#!/usr/bin/python3
"""The README runner (scripts/check-readme.py) catches what breaks a README: a wrong flag in a
block or in the commands table, an exit status the README does not give, an unclosed fence, a
block that hangs, a block that writes into the project tree, a figure the program no longer
prints. Each case is a small README run through the real runner and the real program.

Usage: check_readme_test.py PROJECT_DIR PROGRAM
"""

import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

PROJECT = None
PROGRAM = None


def run_checker(readme_text):
    with tempfile.TemporaryDirectory(prefix="readme-test-") as d:
        path = os.path.join(d, "README.md")
        with open(path, "w", encoding="utf-8") as f:
            f.write(textwrap.dedent(readme_text))
        p = subprocess.run(["/usr/bin/python3", os.path.join(PROJECT, "scripts", "check-readme.py"),
                            "--readme", path, "--project", PROJECT, "--program", PROGRAM],
                           capture_output=True, text=True, timeout=300)
        return p.returncode, p.stdout + p.stderr


class ReadmeChecker(unittest.TestCase):
    def test_a_good_readme_passes(self):
        rc, out = run_checker("""\
            # t

            | command | what |
            |---|---|
            | `sleipnir route info FILE [--json]` | info |

            <!-- check: run expect="waypoints" -->
            ```sh
            build/bin/sleipnir route info routes/site_visit.rddf
            printf '1,34.87,-116.95,10,5\\n2,91.2,-116.95,10,5\\n' > $TMPDIR/bad.rddf
            build/bin/sleipnir route info $TMPDIR/bad.rddf   # exit 2
            ```
            """)
        self.assertEqual(rc, 0, out)
        self.assertIn("readme: 2 passed, 0 skipped, 0 failed", out)

    def test_a_wrong_flag_in_a_block_fails_naming_its_line(self):
        rc, out = run_checker("""\
            # t

            <!-- check: run -->
            ```sh
            build/bin/sleipnir route info routes/site_visit.rddf
            build/bin/sleipnir route info routes/site_visit.rddf --jsn
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:6: `sleipnir route info` has no flag --jsn", out)

    def test_a_wrong_flag_in_the_commands_table_fails_naming_its_line(self):
        rc, out = run_checker("""\
            # t

            | command | what |
            |---|---|
            | `sleipnir sim [--trials N] [--sede S]` | trials |
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:5: `sleipnir sim` has no flag --sede", out)

    def test_an_exit_status_the_readme_does_not_give_fails(self):
        rc, out = run_checker("""\
            # t

            <!-- check: run -->
            ```sh
            printf '1,34.87,-116.95,10,5\\n2,91.2,-116.95,10,5\\n' > $TMPDIR/bad.rddf
            build/bin/sleipnir route info $TMPDIR/bad.rddf
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:6: exit status 2, the README gives 0", out)
        self.assertIn("bad.rddf:2: latitude 91.2", out)

    def test_an_unclosed_fence_fails(self):
        rc, out = run_checker("""\
            # t

            <!-- check: skip "prose" -->
            ```sh
            build/bin/sleipnir route info routes/site_visit.rddf
            ## Next section

            text
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:4: the code fence opened here runs into the heading on line 6", out)
        rc, out = run_checker("# t\n\n```cpp\nint x;\n")
        self.assertIn("README.md:3: the code fence opened here is never closed", out)

    def test_a_block_that_hangs_is_stopped_at_its_limit_and_named(self):
        rc, out = run_checker("""\
            # t

            <!-- check: run timeout=2 -->
            ```sh
            true
            sleep 600
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:6: stopped at the block's time limit of 2 s", out)

    def test_a_block_that_writes_into_the_project_tree_fails(self):
        rc, out = run_checker("""\
            # t

            <!-- check: run -->
            ```sh
            build/bin/sleipnir route export routes/site_visit.rddf --kml stray.kml
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:4: the block writes into the project tree: stray.kml", out)
        self.assertFalse(os.path.exists(os.path.join(PROJECT, "stray.kml")))

    def test_a_figure_the_program_no_longer_prints_fails(self):
        rc, out = run_checker("""\
            # t

            <!-- check: run expect="waypoints: 9\\b" -->
            ```sh
            build/bin/sleipnir route info routes/site_visit.rddf
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:4: the output does not show what the README states", out)

    def test_a_device_block_is_skipped_with_its_reason_and_its_flags_checked(self):
        rc, out = run_checker("""\
            # t

            <!-- check: flags "needs a GPS receiver on a serial port" -->
            ```sh
            build/bin/sleipnir gps listen --device /dev/ttyUSB0 --baud 57600
            ```
            """)
        self.assertEqual(rc, 0, out)
        self.assertIn("SKIPPED  README.md:4: skipped (needs a GPS receiver on a serial port); flags checked", out)
        self.assertIn("0 passed, 1 skipped", out)
        rc, out = run_checker("""\
            # t

            <!-- check: flags "needs a GPS receiver" -->
            ```sh
            build/bin/sleipnir gps listen --devise /dev/ttyUSB0
            ```
            """)
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:5: `sleipnir gps listen` has no flag --devise", out)

    def test_a_shell_block_without_a_marker_fails(self):
        rc, out = run_checker("# t\n\n```sh\ntrue\n```\n")
        self.assertEqual(rc, 1, out)
        self.assertIn("README.md:3: a shell block without a check marker", out)


if __name__ == "__main__":
    PROJECT, PROGRAM = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
