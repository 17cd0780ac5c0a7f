"""Render docs/images/lsp-diagnostics.png: Neovim with the ABPL language server, showing diagnostics.

    .venv/bin/python editors/screenshot.py

Runs `nvim` (with editors/nvim on its runtime path and the server started as
`python -m abpl.lsp`) inside a detached tmux session, waits until the server's
diagnostics are on screen, opens the diagnostic float on the first error, captures
the pane with its colours (`tmux capture-pane -e`) and draws it with Pillow.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images" / "lsp-diagnostics.png"
COLS, ROWS = 104, 30
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"
FONT_BOLD = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono-Bold.ttf"

INIT = """
vim.opt.runtimepath:prepend({nvim_dir})
vim.g.abpl_lsp_cmd = {{ {python}, "-m", "abpl.lsp" }}
vim.opt.termguicolors = true
vim.opt.number = true
vim.opt.signcolumn = "yes"
vim.opt.laststatus = 2
vim.opt.shortmess:append("I")
vim.cmd("syntax on")
vim.cmd("filetype plugin on")
vim.diagnostic.config({{ virtual_text = {{ prefix = "●" }}, severity_sort = true, float = {{ border = "rounded", source = "always" }} }})
vim.cmd("highlight Normal guibg=#1e1e2e guifg=#cdd6f4")
vim.cmd("highlight LineNr guifg=#6c7086")
vim.cmd("highlight SignColumn guibg=#1e1e2e")
vim.cmd("highlight Keyword guifg=#cba6f7")
vim.cmd("highlight Statement guifg=#f38ba8")
vim.cmd("highlight Type guifg=#f9e2af")
vim.cmd("highlight Constant guifg=#fab387")
vim.cmd("highlight Number guifg=#fab387")
vim.cmd("highlight Comment guifg=#7f849c")
vim.cmd("highlight NormalFloat guibg=#313244 guifg=#cdd6f4")
vim.cmd("highlight FloatBorder guibg=#313244 guifg=#89b4fa")
vim.cmd("highlight StatusLine guibg=#313244 guifg=#cdd6f4")
vim.cmd("highlight DiagnosticError guifg=#f38ba8")
vim.cmd("highlight DiagnosticUnderlineError gui=undercurl guisp=#f38ba8")
"""

SAMPLE_EDITS = [
    ("robot.arm.holding == None;", "robot.arm.holdin == None;"),
    ("group leg(Leg) [4] {}", "group leg(Legs) [4] {}"),
    ("table_top.upside_down == False;", "table_top.upside_down == Flase;"),
]


def tmux(*args: str) -> str:
    return subprocess.run(["tmux", *args], check=True, capture_output=True, text=True).stdout


def capture(session: str) -> str:
    return tmux("capture-pane", "-p", "-e", "-t", session)


def main() -> int:
    if shutil.which("nvim") is None or shutil.which("tmux") is None:
        print("needs nvim and tmux", file=sys.stderr)
        return 1
    work = Path(tempfile.mkdtemp(prefix="abpl-shot-"))
    text = (ROOT / "examples" / "lack_table" / "blueprint.abpl").read_text()
    for old, new in SAMPLE_EDITS:
        text = text.replace(old, new, 1)
    (work / "blueprint.abpl").write_text(text)
    init = work / "init.lua"
    init.write_text(INIT.format(nvim_dir=repr(str(ROOT / "editors" / "nvim")), python=repr(sys.executable)))
    session = f"abplshot{int(time.time())}"
    line = text.splitlines().index("    robot.arm.holdin == None;") + 1
    tmux("new-session", "-d", "-s", session, "-x", str(COLS), "-y", str(ROWS),
         f"cd {work} && TERM=tmux-256color nvim -u {init} +{line - 4} blueprint.abpl")
    try:
        tmux("set-option", "-t", session, "-g", "status", "off")
        tmux("set-option", "-ga", "terminal-overrides", ",*:Tc")
        deadline = time.time() + 30
        while "● no member" not in re.sub(r"\x1b\[[0-9;:]*m", "", capture(session)):
            if time.time() > deadline:
                print(capture(session), file=sys.stderr)
                raise SystemExit("no diagnostics on screen after 30 s")
            time.sleep(0.2)
        tmux("send-keys", "-t", session, f":{line}", "Enter", "14|", "")
        tmux("send-keys", "-t", session, ":lua vim.diagnostic.open_float()", "Enter")
        time.sleep(1.0)
        screen = capture(session)
    finally:
        subprocess.run(["tmux", "kill-session", "-t", session], capture_output=True)
    render(screen, OUT)
    print(f"wrote {OUT}")
    return 0


# ------------------------------------------------------------------ rendering
BASE16 = ["#1e1e2e", "#f38ba8", "#a6e3a1", "#f9e2af", "#89b4fa", "#cba6f7", "#94e2d5", "#bac2de",
          "#585b70", "#f38ba8", "#a6e3a1", "#f9e2af", "#89b4fa", "#cba6f7", "#94e2d5", "#a6adc8"]
DEFAULT_FG, DEFAULT_BG = "#cdd6f4", "#1e1e2e"


def color256(n: int) -> str:
    if n < 16:
        return BASE16[n]
    if n < 232:
        n -= 16
        steps = [0, 95, 135, 175, 215, 255]
        return "#%02x%02x%02x" % (steps[n // 36], steps[(n // 6) % 6], steps[n % 6])
    v = 8 + (n - 232) * 10
    return "#%02x%02x%02x" % (v, v, v)


def parse_ansi(screen: str):
    """Rows of (char, fg, bg, bold, underline) from text with SGR escapes."""
    rows = []
    state = {"fg": None, "bg": None, "bold": False, "ul": False, "rev": False}
    for raw in screen.split("\n")[:ROWS]:
        row = []
        i = 0
        while i < len(raw):
            m = re.match(r"\x1b\[([0-9;:]*)m", raw[i:])
            if m:
                apply_sgr(state, m.group(1))
                i += m.end()
                continue
            if raw[i] == "\x1b":  # any other escape: skip it
                m = re.match(r"\x1b\[[0-9;?]*[A-Za-z]", raw[i:])
                i += m.end() if m else 1
                continue
            fg, bg = state["fg"] or DEFAULT_FG, state["bg"] or DEFAULT_BG
            if state["rev"]:
                fg, bg = bg, fg
            row.append((raw[i], fg, bg, state["bold"], state["ul"]))
            i += 1
        rows.append(row)
    return rows


def apply_sgr(state: dict, params: str) -> None:
    codes = [int(p) if p.isdigit() else 0 for p in re.split(r"[;:]", params)] if params else [0]
    i = 0
    while i < len(codes):
        c = codes[i]
        if c == 0:
            state.update(fg=None, bg=None, bold=False, ul=False, rev=False)
        elif c == 1:
            state["bold"] = True
        elif c == 22:
            state["bold"] = False
        elif c in (4, 21):
            state["ul"] = True
        elif c == 24:
            state["ul"] = False
        elif c == 7:
            state["rev"] = True
        elif c == 27:
            state["rev"] = False
        elif 30 <= c <= 37:
            state["fg"] = BASE16[c - 30]
        elif 90 <= c <= 97:
            state["fg"] = BASE16[c - 90 + 8]
        elif 40 <= c <= 47:
            state["bg"] = BASE16[c - 40]
        elif 100 <= c <= 107:
            state["bg"] = BASE16[c - 100 + 8]
        elif c == 39:
            state["fg"] = None
        elif c == 49:
            state["bg"] = None
        elif c in (38, 48, 58) and i + 1 < len(codes):
            key = {38: "fg", 48: "bg", 58: None}[c]
            if codes[i + 1] == 5 and i + 2 < len(codes):
                if key:
                    state[key] = color256(codes[i + 2])
                i += 2
            elif codes[i + 1] == 2 and i + 4 < len(codes):
                if key:
                    state[key] = "#%02x%02x%02x" % tuple(codes[i + 2:i + 5])
                i += 4
        i += 1


def render(screen: str, out: Path) -> None:
    font = ImageFont.truetype(FONT, 16)
    bold = ImageFont.truetype(FONT_BOLD, 16)
    cw = round(font.getlength("M"))
    ch = 21
    pad = 14
    img = Image.new("RGB", (COLS * cw + 2 * pad, ROWS * ch + 2 * pad), DEFAULT_BG)
    draw = ImageDraw.Draw(img)
    for y, row in enumerate(parse_ansi(screen)):
        for x, (c, fg, bg, is_bold, ul) in enumerate(row):
            px, py = pad + x * cw, pad + y * ch
            if bg != DEFAULT_BG:
                draw.rectangle([px, py, px + cw, py + ch], fill=bg)
            if c != " ":
                draw.text((px, py + 2), c, font=bold if is_bold else font, fill=fg)
            if ul:
                draw.line([px, py + ch - 3, px + cw, py + ch - 3], fill=fg)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)


if __name__ == "__main__":
    raise SystemExit(main())
