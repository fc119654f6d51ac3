#!/usr/bin/python3
"""Runs the README's commands and checks that it renders as intended.

Every shell block (```sh) carries a marker on the line before it, an HTML comment that
Markdown does not show:

  <!-- check: run [exit=N] [timeout=S] [sub="OLD=>NEW"]... [expect="REGEX"]... [needs=PATH]... [in=project] -->
      run the block's commands, one after another, from a clean temporary folder that holds
      the project's files (links to them) and ../shared beside it; each command must exit
      with N (default 0; a command line may end in `# exit N` for its own status), the block
      must end within S seconds (default 300), `sub` shortens a long run (e.g.
      sub="--trials 300=>--trials 2"), every `expect` must match the block's standard output
      (the figures the README states beside it), and nothing may be written into the project
      tree. `in=project` runs it in the project itself (scripts that build it). `needs=PATH` (relative
      to the project): without it the block is skipped, saying so (the shared data).
  <!-- check: flags "REASON" -->
      the block needs what a test machine lacks (a device, a vehicle, a cluster): its
      `sleipnir` commands are only checked for their flags (`--help` must list each one),
      and the block is reported as skipped with REASON.
  <!-- check: skip "REASON" -->
      not run at all; reported as skipped with REASON.

Every row of a table whose first cell is a `sleipnir ...` command is checked the same way
(each flag in it must be one the subcommand's `--help` lists). Every code fence must be
closed before the next heading or the next fence with a language.

Exit status 0 when every check passed, 1 when one failed (each failure printed as
README.md:LINE: reason), 2 for bad usage.
"""

import argparse
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")
MARKER = re.compile(r"^\s*<!--\s*check:\s*(.*?)\s*-->\s*$")
FLAG = re.compile(r"(?<![\w-])(--[a-z][a-z0-9-]*)")


@dataclass
class Block:
    line: int  # the fence's line (1-based)
    lang: str
    lines: list  # (line number, text)
    marker: dict = None
    marker_line: int = 0


@dataclass
class Result:
    failures: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    passed: list = field(default_factory=list)


def parse_marker(text, where):
    """check: MODE key=value ... -> dict; raises ValueError naming what is wrong."""
    words = shlex.split(text)
    if not words:
        raise ValueError(f"{where}: empty check marker")
    mode = words[0]
    marker = {"mode": mode, "exit": 0, "timeout": 300.0, "sub": [], "expect": [], "in": "temp", "reason": "", "needs": []}
    if mode in ("flags", "skip"):
        if len(words) != 2:
            raise ValueError(f'{where}: `check: {mode}` takes one quoted reason: check: {mode} "why"')
        marker["reason"] = words[1]
        return marker
    if mode != "run":
        raise ValueError(f"{where}: unknown check mode '{mode}' (run, flags or skip)")
    for word in words[1:]:
        key, eq, value = word.partition("=")
        if not eq:
            raise ValueError(f"{where}: '{word}' is not key=value")
        if key == "exit":
            marker["exit"] = int(value)
        elif key == "timeout":
            marker["timeout"] = float(value)
        elif key == "sub":
            old, arrow, new = value.partition("=>")
            if not arrow:
                raise ValueError(f"{where}: sub needs OLD=>NEW, got '{value}'")
            marker["sub"].append((old, new))
        elif key == "expect":
            marker["expect"].append(re.compile(value))
        elif key == "needs":
            marker["needs"].append(value)
        elif key == "in":
            if value not in ("project", "temp"):
                raise ValueError(f"{where}: in= is project or temp, got '{value}'")
            marker["in"] = value
        else:
            raise ValueError(f"{where}: unknown key '{key}'")
    return marker


def scan(readme_path, text):
    """The fenced blocks, with their markers, and the rendering problems (unclosed fences)."""
    name = os.path.basename(readme_path)
    problems, blocks = [], []
    lines = text.split("\n")
    open_block = None
    pending_marker = None
    for i, raw in enumerate(lines, start=1):
        m = FENCE.match(raw)
        if open_block is not None:
            if m and m.group(2)[0] == open_block.fence[0] and len(m.group(2)) >= len(open_block.fence) \
                    and not m.group(3).strip():
                blocks.append(open_block)
                open_block = None
            elif m and m.group(3).strip():
                problems.append(f"{name}:{open_block.line}: the code fence opened here is not closed before "
                                f"line {i} opens another ({raw.strip()})")
                open_block = None
            elif open_block.lang in ("sh", "bash", "shell", "console", "") and raw.startswith("#") and \
                    re.match(r"^#{1,6} ", raw):
                problems.append(f"{name}:{open_block.line}: the code fence opened here runs into the heading on "
                                f"line {i} ({raw.strip()}): close it")
                open_block = None
            else:
                open_block.lines.append((i, raw))
            continue
        if m:
            open_block = Block(line=i, lang=m.group(3).strip().split(" ")[0] if m.group(3).strip() else "", lines=[])
            open_block.fence = m.group(2)
            if pending_marker is not None and pending_marker[0] == i - 1:
                open_block.marker_line = pending_marker[0]
                try:
                    open_block.marker = parse_marker(pending_marker[1], f"{name}:{pending_marker[0]}")
                except ValueError as e:
                    problems.append(str(e))
            pending_marker = None
            continue
        mk = MARKER.match(raw)
        if mk:
            pending_marker = (i, mk.group(1))
        elif raw.strip():
            if pending_marker is not None:
                problems.append(f"{name}:{pending_marker[0]}: a check marker must stand on the line just before "
                                f"its code fence")
            pending_marker = None
    if open_block is not None:
        problems.append(f"{name}:{open_block.line}: the code fence opened here is never closed")
    return blocks, problems


def logical_commands(block):
    """(first line, command, expected exit or None) for each command of a shell block, backslash
    continuations joined; `# exit N` at the end of a command gives its own expected status."""
    commands, pending, start = [], "", 0
    for number, raw in block.lines:
        stripped = raw.rstrip()
        if not pending:
            start = number
        if stripped.endswith("\\"):
            pending += stripped[:-1] + " "
            continue
        pending += stripped
        command = pending.strip()
        pending = ""
        if not command or command.startswith("#"):
            continue
        expected = None
        m = re.search(r"\s#\s*exit\s+(\d+)\b.*$", command)
        if m:
            expected = int(m.group(1))
        commands.append((start, command, expected))
    return commands


def sleipnir_invocations(command):
    """[(subcommand words, flags)] for every `sleipnir ...` invocation in a shell command line, and
    [("scripts/X.sh",), flags] for every script of the project (its flags before a lone `--`)."""
    found = []
    for segment in re.split(r"[;&|]+|\bdo\b|\bthen\b", strip_comment(command)):
        try:
            words = shlex.split(segment)
        except ValueError:
            words = segment.split()
        for k, w in enumerate(words):
            if re.fullmatch(r"scripts/[\w-]+\.sh", w):
                rest = words[k + 1:]
                if "--" in rest:
                    rest = rest[:rest.index("--")]
                flags = [x.split("=")[0] for x in rest if x.startswith("--")]
                if flags:  # a script is asked for its --help only when the README gives it flags
                    found.append(([w], flags, True))
                break
            if os.path.basename(w) in ("sleipnir", "sleipnir-vehicle") or w.endswith("/sleipnir"):
                sub = []
                for x in words[k + 1:]:
                    if re.fullmatch(r"[a-z][a-z0-9]*", x) and len(sub) < 2:
                        sub.append(x)
                    else:
                        break
                flags = [x.split("=")[0] for x in words[k + 1:] if x.startswith("--")]
                found.append((sub, flags, False))
                break
    return found


def strip_comment(command):
    """The command without a trailing ` # comment` (outside quotes)."""
    quote = None
    for i, c in enumerate(command):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and i > 0 and command[i - 1] in " \t":
            return command[:i].rstrip()
    return command


class HelpCache:
    def __init__(self, program, project):
        self.program = program
        self.project = project
        self.cache = {}

    def flags(self, sub, script=False):
        """The flags `sleipnir SUB --help` (or `scripts/X.sh --help`) lists (a set), or an error string."""
        key = (script, *sub)
        if key not in self.cache:
            argv = [os.path.join(self.project, sub[0]), "--help"] if script else [self.program, *sub, "--help"]
            try:
                p = subprocess.run(argv, capture_output=True, text=True, timeout=30)
            except (OSError, subprocess.TimeoutExpired) as e:
                self.cache[key] = f"`sleipnir {' '.join(sub)} --help` did not run: {e}"
            else:
                if p.returncode != 0:
                    self.cache[key] = (f"`sleipnir {' '.join(sub)} --help` exits {p.returncode}: "
                                       f"{(p.stderr or p.stdout).strip().splitlines()[-1:]}")
                else:
                    self.cache[key] = set(FLAG.findall(p.stdout))
        return self.cache[key]

    def check(self, sub, flags, script=False):
        """Problems with these flags for this subcommand (empty when every flag is known)."""
        known = self.flags(sub, script)
        if isinstance(known, str):
            return [known]
        known = known | {"--help"}
        what = sub[0] if script else "sleipnir " + " ".join(sub)
        return [f"`{what.strip()}` has no flag {f}" for f in flags if f not in known]


def check_table_rows(name, text, helps, result):
    for i, raw in enumerate(text.split("\n"), start=1):
        m = re.match(r"^\|\s*`((?:build/bin/)?sleipnir(?:-vehicle)?\b[^`]*)`\s*\|", raw)
        if not m:
            continue
        cell = m.group(1).replace("\\|", "|")
        words = cell.split()
        sub = []
        for w in words[1:]:
            if re.fullmatch(r"[a-z][a-z0-9]*", w) and len(sub) < 2:
                sub.append(w)
            else:
                break
        flags = sorted(set(FLAG.findall(cell)))
        problems = helps.check(sub, flags)
        for p in problems:
            result.failures.append(f"{name}:{i}: {p}")
        if not problems:
            result.passed.append(f"{name}:{i}: table row `sleipnir {' '.join(sub)}`: {len(flags)} flag(s) known")


def mirror_project(project, shared, workdir):
    """A clean folder with links to the project's top-level entries and ../shared beside it."""
    root = os.path.join(workdir, os.path.basename(os.path.abspath(project)))
    os.makedirs(root)
    for entry in os.listdir(project):
        if entry == ".git":
            continue
        os.symlink(os.path.join(os.path.abspath(project), entry), os.path.join(root, entry))
    if shared and os.path.isdir(shared):
        os.symlink(os.path.abspath(shared), os.path.join(workdir, "shared"))
    return root


def tree_state(project):
    """What git sees in the project tree: modified tracked files and untracked files that are not ignored."""
    p = subprocess.run(["git", "-C", project, "status", "--porcelain", "--untracked-files=all"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return None
    return set(p.stdout.splitlines())


def new_entries(root, project):
    """Files a block wrote into the temporary project folder itself (not through a link) that git
    would not ignore there."""
    written = []
    for entry in os.listdir(root):
        path = os.path.join(root, entry)
        if os.path.islink(path):
            continue
        probe = subprocess.run(["git", "-C", project, "check-ignore", "-q", "--no-index", entry + ("/" if os.path.isdir(path) else "")])
        if probe.returncode != 0:
            written.append(entry)
    return sorted(written)


def run_block(name, block, project, shared, result, program_dir):
    marker = block.marker
    commands = logical_commands(block)
    script = ["set +e", "set -o pipefail", 'export PATH="' + program_dir + ':$PATH"']
    for line, command, expected in commands:
        for old, new in marker["sub"]:
            command = command.replace(old, new)
        body = strip_comment(command)
        script.append(f"echo '@@readme-line {line}' >&2")
        if body.endswith("&"):  # started in the background: the block's later commands talk to it
            script.append(body)
            continue
        want = expected if expected is not None else marker["exit"]
        script.append(body)
        script.append(f"__rc=$?; if [ $__rc -ne {want} ]; then "
                      f"echo \"@@readme-fail {line} $__rc {want}\" >&2; exit 97; fi")
    script.append("wait")
    workdir = tempfile.mkdtemp(prefix="readme-check-")
    before = tree_state(project)
    try:
        cwd = project if marker["in"] == "project" else mirror_project(project, shared, workdir)
        started = time.monotonic()
        proc = subprocess.Popen(["bash", "-c", "\n".join(script)], cwd=cwd, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True,
                                env={**os.environ, "TMPDIR": workdir})
        timed_out = False
        try:
            out, err = proc.communicate(timeout=marker["timeout"])
        except subprocess.TimeoutExpired:
            timed_out = True
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
        finally:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # whatever the block left in the background
            except ProcessLookupError:
                pass
        elapsed = time.monotonic() - started
        last_line = block.line
        for m in re.finditer(r"@@readme-line (\d+)", err):
            last_line = int(m.group(1))
        tail = "\n".join(l for l in err.splitlines() if not l.startswith("@@readme"))[-600:]
        failed = False
        if timed_out:
            result.failures.append(f"{name}:{last_line}: stopped at the block's time limit of "
                                   f"{marker['timeout']:g} s (the block starts at line {block.line})")
            failed = True
        else:
            fail = re.search(r"@@readme-fail (\d+) (\d+) (\d+)", err)
            if fail:
                result.failures.append(f"{name}:{fail.group(1)}: exit status {fail.group(2)}, the README gives "
                                       f"{fail.group(3)}\n    {tail.strip()}")
                failed = True
        if not failed:
            for pattern in marker["expect"]:
                if not pattern.search(out):
                    result.failures.append(f"{name}:{block.line}: the output does not show what the README states "
                                           f"(expected /{pattern.pattern}/)\n    output: {out.strip()[-400:]}")
                    failed = True
        if marker["in"] != "project":
            for entry in new_entries(cwd, project):
                result.failures.append(f"{name}:{block.line}: the block writes into the project tree: {entry}")
                failed = True
        after = tree_state(project)
        if before is not None and after is not None and after - before:
            for entry in sorted(after - before):
                result.failures.append(f"{name}:{block.line}: the block writes into the project tree: {entry[3:]}")
            failed = True
        if not failed:
            result.passed.append(f"{name}:{block.line}: {len(commands)} command(s) ran in {elapsed:.1f} s")
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--readme", default="README.md", help="the README to check (default README.md)")
    parser.add_argument("--project", default=".", help="the project root (default .)")
    parser.add_argument("--shared", default=None, help="the shared data folder beside it (default PROJECT/../shared)")
    parser.add_argument("--program", default=None, help="the sleipnir program (default PROJECT/build/bin/sleipnir)")
    parser.add_argument("--only", type=int, default=None, help="run only the block whose fence is on this line")
    parser.add_argument("--no-run", action="store_true", help="check fences, markers and flags; run nothing")
    args = parser.parse_args()

    project = os.path.abspath(args.project)
    shared = args.shared or os.path.join(os.path.dirname(project), "shared")
    program = os.path.abspath(args.program or os.path.join(project, "build", "bin", "sleipnir"))
    name = os.path.basename(args.readme)
    try:
        with open(args.readme, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        print(f"{args.readme}: {e.strerror}", file=sys.stderr)
        return 2
    if not os.access(program, os.X_OK):
        print(f"{program}: not built (the README's commands need it)", file=sys.stderr)
        return 2

    result = Result()
    blocks, problems = scan(args.readme, text)
    result.failures.extend(problems)
    helps = HelpCache(program, project)
    check_table_rows(name, text, helps, result)

    for block in blocks:
        if block.lang not in ("sh", "bash", "shell"):
            continue
        if args.only is not None and block.line != args.only:
            continue
        if block.marker is None:
            if block.marker_line == 0:
                result.failures.append(f"{name}:{block.line}: a shell block without a check marker "
                                       f"(<!-- check: run|flags|skip ... --> on the line before it)")
            continue
        mode = block.marker["mode"]
        absent = [n for n in block.marker["needs"] if not os.path.exists(os.path.join(project, n))]
        if mode == "run" and absent:
            result.skipped.append(f"{name}:{block.line}: skipped: needs {', '.join(absent)} (absent)")
            continue
        if mode == "skip":
            result.skipped.append(f"{name}:{block.line}: skipped: {block.marker['reason']}")
            continue
        flag_problems = []
        for line, command, _ in logical_commands(block):
            for sub, flags, script in sleipnir_invocations(command):
                flag_problems += [f"{name}:{line}: {p}" for p in helps.check(sub, flags, script)]
        result.failures.extend(flag_problems)
        if mode == "flags":
            result.skipped.append(f"{name}:{block.line}: skipped ({block.marker['reason']}); flags checked")
            continue
        if flag_problems or args.no_run:
            continue
        run_block(name, block, project, shared, result, os.path.dirname(program))

    for line in result.passed:
        print(f"passed   {line}")
    for line in result.skipped:
        print(f"SKIPPED  {line}")
    for line in result.failures:
        print(f"FAILED   {line}")
    print(f"readme: {len(result.passed)} passed, {len(result.skipped)} skipped, {len(result.failures)} failed")
    return 1 if result.failures else 0


if __name__ == "__main__":
    sys.exit(main())
