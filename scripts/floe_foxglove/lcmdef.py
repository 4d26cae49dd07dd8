"""Parser of LCM type definitions (.lcm files) that keeps the comments, which
carry floe's units: a comment after a member (and its indented continuation
lines) describes that member, comment lines before a struct describe the
struct, a comment line inside a struct prefixes the next member's description,
and constants declared right after a member name that member's values.

Only the parts of the LCM grammar floe's schemas need are kept: package,
struct, members with fixed or variable dimensions, constants. Anything else is
a ParseError naming file and line."""
import re
from dataclasses import dataclass, field
from typing import List

PRIMITIVES = {"int8_t", "int16_t", "int32_t", "int64_t", "byte", "float", "double", "string", "boolean"}


class ParseError(ValueError):
    pass


@dataclass
class Member:
    name: str
    type: str                      # primitive or "package.struct"
    dims: List[str]                # each a decimal size or the name of a member holding it
    doc: str = ""
    constants: List[tuple] = field(default_factory=list)  # (name, value text)


@dataclass
class Struct:
    package: str
    name: str
    source: str
    doc: str = ""
    members: List[Member] = field(default_factory=list)
    constants: List[tuple] = field(default_factory=list)

    @property
    def full_name(self):
        return f"{self.package}.{self.name}" if self.package else self.name


_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_TOKEN = re.compile(r"(//[^\n]*|/\*.*?\*/|" + _IDENT + r"(?:\." + _IDENT + r")*|-?[0-9][0-9a-fA-FxX.eE+-]*|[{}\[\];,=]|\S)", re.S)


def _tokens(text, path):
    """(token, line, column, first_on_line) for every token; comments are tokens too."""
    out, line_of = [], []
    line, line_start, last_line = 1, 0, 0
    pos = 0
    for m in _TOKEN.finditer(text):
        tok = m.group(1)
        start = m.start(1)
        line += text.count("\n", pos, start)
        line_start = text.rfind("\n", 0, start) + 1
        out.append((tok, line, start - line_start, line != last_line))
        last_line = line + tok.count("\n")
        line = last_line
        pos = m.end(1)
    return out


def _comment_text(tok):
    if tok.startswith("//"):
        return tok[2:].strip()
    return " ".join(l.strip(" *") for l in tok[2:-2].splitlines()).strip()


def parse_file(path):
    try:
        return _parse_file(path)
    except IndexError:
        raise ParseError(f"{path}: unexpected end of file") from None


def _parse_file(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    toks = _tokens(text, path)
    structs, package, i = [], "", 0
    pending = []          # comment lines waiting for the next struct or member

    def err(line, msg):
        raise ParseError(f"{path}:{line}: {msg}")

    def expect(tok_index, what):
        if tok_index >= len(toks) or toks[tok_index][0] != what:
            line = toks[tok_index][1] if tok_index < len(toks) else toks[-1][1]
            got = toks[tok_index][0] if tok_index < len(toks) else "end of file"
            err(line, f"expected '{what}', got '{got}'")

    while i < len(toks):
        tok, line, col, first = toks[i]
        if tok.startswith("//") or tok.startswith("/*"):
            pending.append(_comment_text(tok))
            i += 1
        elif tok == "package":
            package = toks[i + 1][0]
            expect(i + 2, ";")
            pending, i = [], i + 3
        elif tok == "struct":
            s = Struct(package, toks[i + 1][0], path, doc=" ".join(p for p in pending if p))
            pending = []
            expect(i + 2, "{")
            i = _parse_body(toks, i + 3, s, err)
            structs.append(s)
        else:
            err(line, f"expected 'package' or 'struct', got '{tok}'")
    return structs


def _parse_body(toks, i, s, err):
    pending = []
    last = None           # (member, line, column) of the last member, for continuation comments
    while True:
        if i >= len(toks):
            err(toks[-1][1], f"struct {s.name}: missing '}}'")
        tok, line, col, first = toks[i]
        if tok == "}":
            return i + 1
        if tok.startswith("//") or tok.startswith("/*"):
            text = _comment_text(tok)
            if last is not None and (line == last[1] or (first and col > last[2] and not pending)):
                m = last[0]
                m.doc = (m.doc + " " + text).strip() if m.doc else text
                last = (m, line, last[2])  # further indented lines continue it
            else:
                pending.append(text)
                last = None
            i += 1
            continue
        if tok == "const":
            ctype = toks[i + 1][0]
            j, consts = i + 2, []
            while True:
                name, eq, value = toks[j][0], toks[j + 1][0], toks[j + 2][0]
                if eq != "=":
                    err(toks[j][1], f"struct {s.name}: expected '=' after constant {name}")
                consts.append((name, value))
                j += 3
                if toks[j][0] == ",":
                    j += 1
                    continue
                if toks[j][0] != ";":
                    err(toks[j][1], f"struct {s.name}: expected ';' after constant {name}")
                break
            s.constants.extend(consts)
            # Constants right after a member of the same type name its values.
            if last is not None and last[0].type == ctype and not last[0].dims:
                last[0].constants.extend(consts)
                # A comment line right below such constants explains them.
                last = (last[0], toks[j][1], last[2] - 1)
            i = j + 1
            continue
        mtype, start_line, start_col = tok, line, col
        if mtype not in PRIMITIVES and not re.fullmatch(_IDENT + r"(\." + _IDENT + r")?", mtype):
            err(line, f"struct {s.name}: expected a member type, got '{mtype}'")
        j = i + 1
        while True:
            name = toks[j][0]
            if not re.fullmatch(_IDENT, name):
                err(toks[j][1], f"struct {s.name}: expected a member name, got '{name}'")
            j += 1
            dims = []
            while toks[j][0] == "[":
                dims.append(toks[j + 1][0])
                if toks[j + 2][0] != "]":
                    err(toks[j][1], f"struct {s.name}: expected ']' in the dimensions of {name}")
                j += 3
            if "." not in mtype and mtype not in PRIMITIVES:
                full = f"{s.package}.{mtype}" if s.package else mtype
            else:
                full = mtype
            m = Member(name, full, dims, doc=" ".join(p for p in pending if p))
            pending = []
            s.members.append(m)
            if toks[j][0] == ",":
                j += 1
                continue
            if toks[j][0] != ";":
                err(toks[j][1], f"struct {s.name}: expected ';' after member {name}, got '{toks[j][0]}'")
            break
        for d in m.dims:
            if not d.isdigit() and d not in [x.name for x in s.members]:
                err(start_line, f"struct {s.name}: dimension '{d}' of {m.name} is not an earlier member")
        last = (m, toks[j][1], start_col)
        i = j + 1
