#!/usr/bin/env python3
"""Docs that cannot go stale: the commands and outputs shown in README.md and docs/*.md, run with cram.

Every fenced block (```) whose first line starts with "$ " is a transcript: lines "$ CMD" are commands,
the lines after one (up to the next "$ " or the fence) its expected output, stdout and stderr together as
a terminal shows them. A command whose line says "# exit N" must exit with N. An output line may end in
" (re)" or " (glob)" for a part that varies (cram's syntax). An indented block (4 spaces) of "$ CMD"
lines only, as README.md has, shows commands without their output: each must succeed (or exit with the
N of its "# exit N"). A block preceded by the line "<!-- no-doc-test -->" is not checked (e.g. timings).

  doc_tests.py check --exe build/cli/wncs --work DIR FILE.md...   write DIR/<doc>.t and run cram on them
  doc_tests.py update --exe build/cli/wncs --work DIR FILE.md...  run them and write the actual outputs
                                                                   back into FILE.md (the docs' regeneration;
                                                                   review with git diff)

Each document runs in its own fresh folder holding a copy of examples/ (so `examples/paper.toml` and
friends resolve as in the repository), with the wncs under test first on PATH.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

FENCE = re.compile(r"^```")
CRAM = shutil.which("cram") or shutil.which("cram3")  # Debian's python3-cram installs cram3
EXIT = re.compile(r"#\s*exit (\d+)\s*(,|$)")


def blocks(md_lines):
    """(start, end) line indices of the transcript blocks' contents (exclusive of the fences)."""
    out, i, skip_next = [], 0, False
    while i < len(md_lines):
        line = md_lines[i]
        if line.strip() == "<!-- no-doc-test -->":
            skip_next = True
        elif FENCE.match(line):
            j = i + 1
            while j < len(md_lines) and not FENCE.match(md_lines[j]):
                j += 1
            if j < len(md_lines) and j > i + 1 and md_lines[i + 1].startswith("$ ") and not skip_next:
                out.append((i + 1, j))
            skip_next = False
            i = j
        elif line.strip():
            skip_next = skip_next and line.strip().startswith("<!--")
        i += 1
    return out


def command_blocks(md_lines):
    """(start, end) of indented blocks whose every non-empty line is "    $ CMD" (commands, no outputs)."""
    out, i = [], 0
    in_fence = False
    while i < len(md_lines):
        if FENCE.match(md_lines[i]):
            in_fence = not in_fence
        elif not in_fence and md_lines[i].startswith("    $ ") and (i == 0 or not md_lines[i - 1].strip()):
            j = i
            while j < len(md_lines) and md_lines[j].startswith("    $ "):
                j += 1
            skip = i >= 2 and md_lines[i - 2].strip() == "<!-- no-doc-test -->"
            if (j == len(md_lines) or not md_lines[j].strip()) and not skip:
                out.append((i, j))
            i = j
            continue
        i += 1
    return out


def transcript(lines):
    """[(command, [expected lines])] of one block."""
    cmds = []
    for line in lines:
        if line.startswith("$ "):
            cmds.append((line[2:], []))
        else:
            cmds[-1][1].append(line)
    return cmds


def to_cram(md_path, md_lines, src_dir):
    t = [f"Generated from {os.path.relpath(md_path, src_dir)} by scripts/doc_tests.py: edit the document, not this file.",
         "  $ cp -r \"$WNCS_SOURCE_DIR/examples\" examples", ""]
    for b, (s, e) in enumerate(blocks(md_lines)):
        t.append(f"block {b} (line {s})")
        for cmd, out in transcript(md_lines[s:e]):
            t.append(f"  $ {cmd}")
            t.extend(f"  {o}" if o else "  " for o in out)
            m = EXIT.search(cmd)
            if m and m.group(1) != "0":
                t.append(f"  [{m.group(1)}]")
        t.append("")
    for s, e in command_blocks(md_lines):
        t.append(f"commands (line {s}): each succeeds")
        for line in md_lines[s:e]:
            cmd = line[6:]
            t.append(f"  $ {{ {cmd}")
            t.append("  > } > /dev/null 2>&1")
            m = EXIT.search(cmd)
            if m and m.group(1) != "0":
                t.append(f"  [{m.group(1)}]")
        t.append("")
    return "\n".join(t) + "\n"


def env_for(exe, src_dir):
    env = dict(os.environ)
    env["PATH"] = os.path.dirname(os.path.abspath(exe)) + os.pathsep + env.get("PATH", "")
    env["WNCS_SOURCE_DIR"] = os.path.abspath(src_dir)
    env["COLUMNS"] = "100"
    env.pop("WNCS_QUIET", None)
    return env


def run_cram(paths, env, work, interactive=False):
    args = [CRAM, "--shell=/bin/bash"] + (["-y", "-i"] if interactive else []) + paths
    return subprocess.run(args, env=env, cwd=work).returncode


def unescape(line):
    """cram writes a line with non-ASCII bytes as its Python-escaped form plus " (esc)": the document gets
    the text itself (cram matches the literal UTF-8 line too)."""
    if not line.endswith(" (esc)"):
        return line
    raw = line[: -len(" (esc)")].encode("ascii", "backslashreplace").decode("unicode_escape").encode("latin-1")
    return raw.decode("utf-8", errors="replace")


def parse_cram_back(t_text):
    """The patched .t -> [(block index, [(command, [output lines])])]."""
    res, cur = [], None
    for line in t_text.split("\n"):
        m = re.match(r"^block (\d+) \(line \d+\)$", line)
        if m:
            cur = (int(m.group(1)), [])
            res.append(cur)
            continue
        if cur is None:
            continue
        if line.startswith("commands (line"):
            cur = None
            continue
        if line.startswith("  $ "):
            cur[1].append((line[4:], []))
        elif line.startswith("  ") and cur[1]:
            cur[1][-1][1].append(unescape(line[2:]))
        elif line == "" and cur[1]:
            pass
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["check", "update"])
    ap.add_argument("--exe", required=True, help="the wncs executable under test")
    ap.add_argument("--work", required=True, help="folder for the generated .t files (emptied first)")
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("docs", nargs="+")
    a = ap.parse_args()
    if CRAM is None:
        print("doc_tests: cram not installed (Debian python3-cram; scripts/install-deps.sh)", file=sys.stderr)
        return 77
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    env = env_for(a.exe, a.source)
    made = []
    for d in a.docs:
        with open(d, encoding="utf-8") as f:
            lines = f.read().split("\n")
        if not blocks(lines) and not command_blocks(lines):
            print(f"doc_tests: {d}: no transcript block", file=sys.stderr)
            return 1
        name = os.path.relpath(d, a.source).replace("/", "_").replace(".md", "") + ".t"
        p = os.path.join(a.work, name)
        with open(p, "w", encoding="utf-8") as f:
            f.write(to_cram(d, lines, a.source))
        made.append((d, lines, p))
    if a.mode == "check":
        return run_cram([p for _, _, p in made], env, a.work)
    run_cram([p for _, _, p in made], env, a.work)
    for d, lines, p in made:
        if not os.path.exists(p + ".err"):  # cram writes FILE.t.err with the actual output when it differs
            continue
        with open(p + ".err", encoding="utf-8") as f:
            back = parse_cram_back(f.read())
        bl = blocks(lines)
        new = list(lines)
        for bi, cmds in reversed(back):  # from the end, so earlier line numbers stay valid
            s, e = bl[bi]
            body = []
            for cmd, out in cmds:
                body.append("$ " + cmd)
                if out and re.fullmatch(r"\[\d+\]", out[-1]):
                    out = out[:-1]
                body.extend(out)
            new[s:e] = body
        if new != lines:
            with open(d, "w", encoding="utf-8") as f:
                f.write("\n".join(new))
            print(f"doc_tests: updated {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
