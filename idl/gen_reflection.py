#!/usr/bin/env python3
"""Generate dockline_msgs_reflection.cpp (see include/dockline/reflect.hpp) from the IDL files.

Parses the subset of IDL that dockline_msgs uses: #include / #ifndef / #define / #endif
lines, nested modules, `const <type> NAME = <expr>;`, `@final struct X_ { members };`
with members of primitive, string, string<N>, sequence<T[, N]>, fixed-array and struct
types, and `//` comments carrying the unit in square brackets. It also enforces the
conventions of ARCHITECTURE §3-4 (every struct @final, names ending in '_', no @key /
@optional / unions / enums, lower-case field names, a [unit] on every field), so a
message that breaks them stops the build with the file and line named.

Usage: gen_reflection.py --base-dir DIR [--header H]... -o OUT.cpp FILE.idl...
Standard library only.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field

# IDL name -> (reflect::Kind, C type as idlc emits it)
PRIMITIVES = {
    "boolean": ("Bool", "bool"),
    "char": ("Char", "char"),
    "octet": ("Octet", "uint8_t"),
    "int8": ("Int8", "int8_t"),
    "uint8": ("UInt8", "uint8_t"),
    "int16": ("Int16", "int16_t"),
    "uint16": ("UInt16", "uint16_t"),
    "int32": ("Int32", "int32_t"),
    "uint32": ("UInt32", "uint32_t"),
    "int64": ("Int64", "int64_t"),
    "uint64": ("UInt64", "uint64_t"),
    "float": ("Float", "float"),
    "double": ("Double", "double"),
}
# Classic IDL spellings accepted as synonyms.
LEGACY = {
    ("short",): "int16",
    ("unsigned", "short"): "uint16",
    ("long",): "int32",
    ("unsigned", "long"): "uint32",
    ("long", "long"): "int64",
    ("unsigned", "long", "long"): "uint64",
}
INT_RANGES = {
    "int8": (-(2**7), 2**7 - 1), "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1), "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1), "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1), "uint64": (0, 2**64 - 1),
    "octet": (0, 255),
}
UNSUPPORTED = {"union", "enum", "typedef", "interface", "bitmask", "bitset", "valuetype",
               "exception", "native", "any", "wchar", "wstring", "fixed", "map"}
FIELD_NAME_RE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")  # ROS 2 field name rule


class IdlError(Exception):
    pass


@dataclass
class Tok:
    kind: str   # id num str chr op comment
    text: str
    file: str
    line: int
    own_line: bool = False  # comment alone on its line


@dataclass
class TypeRef:
    kind: str                       # prim string struct sequence
    prim: str = ""                  # prim: IDL name
    bound: int = 0                  # string<N> / sequence<T, N>
    elem: "TypeRef | None" = None   # sequence element
    struct: "Struct | None" = None


@dataclass
class Member:
    name: str
    type: TypeRef
    dims: list
    unit: str
    doc: str
    line: int


@dataclass
class Const:
    name: str
    type_text: str
    value: str        # IDL literal
    py_value: object
    scope: tuple
    doc: str          # comment lines above the constant
    note: str         # comment after it on the same line


@dataclass
class Struct:
    name: str
    scope: tuple
    members: list = field(default_factory=list)
    doc: str = ""
    file: str = ""
    line: int = 0

    @property
    def dds_name(self):
        return "::".join(self.scope + (self.name,))

    @property
    def c_name(self):
        return "_".join(self.scope + (self.name,))

    @property
    def ros_name(self):
        scope = [s for s in self.scope if s != "dds_"]
        name = self.name[:-1] if self.name.endswith("_") else self.name
        return "/".join(scope + [name])


TOKEN_RE = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+)
  | (?P<nl>\n)
  | (?P<comment>//[^\n]*)
  | (?P<block>/\*.*?\*/)
  | (?P<str>"(?:[^"\\\n]|\\.)*")
  | (?P<chr>'(?:[^'\\\n]|\\.)+')
  | (?P<num>0[xX][0-9a-fA-F]+|(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[dDfF]?)
  | (?P<id>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>::|<<|>>|[{}();<>\[\],=@+\-*/%|&^~])
""", re.VERBOSE | re.DOTALL)


def tokenize(text: str, fname: str) -> list:
    toks = []
    line = 1
    pos = 0
    line_has_token = False
    while pos < len(text):
        m = TOKEN_RE.match(text, pos)
        if not m:
            raise IdlError(f"{fname}:{line}: unexpected character {text[pos]!r}")
        kind = m.lastgroup
        s = m.group()
        if kind == "nl":
            line += 1
            line_has_token = False
        elif kind == "block":
            line += s.count("\n")
        elif kind == "ws":
            pass
        elif kind == "comment":
            toks.append(Tok("comment", s[2:].strip(), fname, line, not line_has_token))
        else:
            toks.append(Tok(kind, s, fname, line))
            line_has_token = True
        pos = m.end()
    return toks


def split_unit(comment: str) -> tuple:
    """'[m/s] surge' -> ('m/s', 'surge'); no leading [..] -> ('', comment)."""
    c = comment.strip()
    if c.startswith("["):
        end = c.find("]")
        if end > 0:
            return c[1:end].strip(), c[end + 1:].strip()
    return "", c


class Parser:
    def __init__(self, model: "Model", toks: list, fname: str):
        self.m = model
        self.toks = toks
        self.pos = 0
        self.fname = fname
        self.pending = []   # own-line comments not yet attached

    # -- token access (comments are skipped but remembered) --
    def _skip(self):
        while self.pos < len(self.toks) and self.toks[self.pos].kind == "comment":
            t = self.toks[self.pos]
            if t.own_line:
                self.pending.append(t)
            self.pos += 1

    def peek(self, k: int = 0):
        self._skip()
        i = self.pos
        seen = 0
        while i < len(self.toks):
            if self.toks[i].kind != "comment":
                if seen == k:
                    return self.toks[i]
                seen += 1
            i += 1
        return Tok("eof", "end of file", self.fname, self.toks[-1].line if self.toks else 1)

    def next(self) -> Tok:
        self._skip()
        if self.pos >= len(self.toks):
            raise IdlError(f"{self.fname}: unexpected end of file")
        t = self.toks[self.pos]
        self.pos += 1
        return t

    def err(self, t, msg):
        return IdlError(f"{self.fname}:{t.line}: {msg}")

    def expect(self, text: str) -> Tok:
        t = self.next()
        if t.text != text:
            raise self.err(t, f"expected '{text}', got '{t.text}'")
        return t

    def ident(self) -> Tok:
        t = self.next()
        if t.kind != "id":
            raise self.err(t, f"expected identifier, got '{t.text}'")
        return t

    def leading_doc(self, decl_line: int) -> str:
        """Own-line comments directly above decl_line (no blank line in between)."""
        run = []
        expect = decl_line - 1
        for t in reversed(self.pending):
            if t.line != expect:
                break
            run.append(t.text)
            expect -= 1
        self.pending = []
        return " ".join(reversed(run)).strip()

    def trailing_comment(self, line: int):
        """A comment right after the token just consumed, on the same line."""
        if self.pos < len(self.toks):
            t = self.toks[self.pos]
            if t.kind == "comment" and not t.own_line and t.line == line:
                self.pos += 1
                return t.text
        return None

    # -- grammar --
    def parse(self, scope: tuple = ()):
        while True:
            t = self.peek()
            if t.kind == "eof":
                if scope:
                    raise IdlError(f"{self.fname}: missing '}}' closing module {'::'.join(scope)}")
                return
            if t.text == "}":
                if not scope:
                    raise self.err(t, "unbalanced '}'")
                return
            self.definition(scope)

    def definition(self, scope: tuple):
        t = self.peek()
        if t.text == ";":
            self.next()
            return
        if t.text == "module":
            self.next()
            name = self.ident().text
            self.expect("{")
            self.pending = []
            self.parse(scope + (name,))
            self.expect("}")
            self.expect(";")
            return
        if t.text == "const":
            self.const(scope)
            return
        annotations = []
        while self.peek().text == "@":
            annotations.append(self.annotation())
        t = self.peek()
        if t.text == "struct":
            self.struct(scope, annotations, t)
            return
        if t.text in UNSUPPORTED:
            raise self.err(t, f"'{t.text}' is not in dockline's IDL subset (use const uint8 <Type>__NAME constants instead of enums)")
        raise self.err(t, f"unexpected '{t.text}'")

    def annotation(self) -> tuple:
        at = self.expect("@")
        name = self.ident().text
        args = []
        if self.peek().text == "(":
            self.next()
            depth = 1
            while depth:
                a = self.next()
                depth += {"(": 1, ")": -1}.get(a.text, 0)
                if depth:
                    args.append(a.text)
        return name, args, at

    def const(self, scope: tuple):
        start = self.expect("const")
        doc = self.leading_doc(start.line)
        type_text, tref = self.type_spec(scope, for_const=True)
        name_tok = self.ident()
        self.expect("=")
        expr = []
        while self.peek().text != ";":
            expr.append(self.next())
        end = self.expect(";")
        note = self.trailing_comment(end.line) or ""
        value, py_value = self.m.const_value(tref, expr, scope, name_tok)
        self.m.add_const(Const(name_tok.text, type_text, value, py_value, scope, doc, note), name_tok)

    def struct(self, scope: tuple, annotations: list, kw: Tok):
        self.next()  # struct
        doc = self.leading_doc(kw.line if not annotations else annotations[0][2].line)
        names = [a[0] for a in annotations]
        for n, _, at in annotations:
            if n not in ("final", "nested", "topic"):
                raise self.err(at, f"annotation @{n} is not allowed on structs (types must be @final, ARCHITECTURE §3)")
        if "final" not in names:
            raise self.err(kw, "struct must be annotated @final (ARCHITECTURE §3)")
        name_tok = self.ident()
        if self.peek().text == ";":
            raise self.err(name_tok, "forward declarations are not supported")
        if self.peek().text == ":":
            raise self.err(name_tok, "struct inheritance is not supported")
        if not name_tok.text.endswith("_") or name_tok.text.endswith("__"):
            raise self.err(name_tok, f"struct name '{name_tok.text}' must end in a single '_' (ROS 2 naming, ARCHITECTURE §3)")
        st = Struct(name_tok.text, scope, doc=doc, file=self.fname, line=name_tok.line)
        self.expect("{")
        self.pending = []
        while self.peek().text != "}":
            self.member(st, scope)
        self.expect("}")
        self.expect(";")
        self.pending = []
        if not st.members:
            raise self.err(name_tok, "empty struct")
        self.m.add_struct(st, name_tok)

    def member(self, st: Struct, scope: tuple):
        first = self.peek()
        if first.text == "@":
            _, _, at = self.annotation()
            raise self.err(at, "member annotations (@key, @optional, ...) are not allowed (ARCHITECTURE §3)")
        doc_above = self.leading_doc(first.line)
        _, tref = self.type_spec(scope)
        decls = []
        while True:
            name_tok = self.ident()
            dims = []
            while self.peek().text == "[":
                self.next()
                expr = []
                while self.peek().text != "]":
                    expr.append(self.next())
                self.expect("]")
                n = self.m.int_expr(expr, scope, name_tok)
                if n <= 0:
                    raise self.err(name_tok, f"array size of '{name_tok.text}' must be positive")
                dims.append(n)
            decls.append((name_tok, dims))
            if self.peek().text == ",":
                self.next()
                continue
            break
        end = self.expect(";")
        trailing = self.trailing_comment(end.line)
        unit, doc = split_unit(trailing or "")
        if not unit and doc_above:
            unit, above_rest = split_unit(doc_above)
            doc = (above_rest + " " + doc).strip() if unit else (doc_above + " " + doc).strip()
        elif doc_above:
            doc = (doc_above + " " + doc).strip()
        for name_tok, dims in decls:
            if not FIELD_NAME_RE.match(name_tok.text):
                raise self.err(name_tok, f"field name '{name_tok.text}' must be lower-case snake_case (ROS 2 field naming)")
            elem = tref.elem if tref.kind == "sequence" else tref
            if not unit and elem.kind != "struct":  # a struct's own fields carry the units
                raise self.err(name_tok, f"field '{st.name}.{name_tok.text}' has no unit: write '// [unit] description' after it, [-] when dimensionless (ARCHITECTURE §4)")
            if any(m.name == name_tok.text for m in st.members):
                raise self.err(name_tok, f"duplicate field '{name_tok.text}'")
            st.members.append(Member(name_tok.text, tref, dims, unit, doc, name_tok.line))

    def type_spec(self, scope: tuple, for_const: bool = False) -> tuple:
        t = self.next()
        words = [t.text]
        if t.text in ("unsigned", "long", "short"):
            while self.peek().text in ("long", "short") and tuple(words + [self.peek().text]) in LEGACY:
                words.append(self.next().text)
            key = tuple(words)
            if key not in LEGACY:
                raise self.err(t, f"unknown type '{' '.join(words)}'")
            return " ".join(words), TypeRef("prim", prim=LEGACY[key])
        if t.text in PRIMITIVES:
            return t.text, TypeRef("prim", prim=t.text)
        if t.text == "string":
            if self.peek().text == "<":
                self.next()
                expr = []
                while self.peek().text != ">":
                    expr.append(self.next())
                self.expect(">")
                n = self.m.int_expr(expr, scope, t)
                if n <= 0:
                    raise self.err(t, "string bound must be positive")
                return f"string<{n}>", TypeRef("string", bound=n)
            return "string", TypeRef("string")
        if t.text == "sequence":
            if for_const:
                raise self.err(t, "sequence constants are not supported")
            self.expect("<")
            _, elem = self.type_spec(scope)
            if elem.kind == "sequence":
                raise self.err(t, "sequences of sequences are not supported (they need a typedef)")
            bound = 0
            if self.peek().text == ",":
                self.next()
                expr = []
                while self.peek().text != ">":
                    expr.append(self.next())
                bound = self.m.int_expr(expr, scope, t)
            if self.peek().text == ">>":
                raise self.err(t, "write '> >' instead of '>>' to close nested template arguments")
            self.expect(">")
            return "sequence", TypeRef("sequence", bound=bound, elem=elem)
        if t.text in UNSUPPORTED or t.text == "long double":
            raise self.err(t, f"type '{t.text}' is not in dockline's IDL subset")
        # scoped name of a struct
        parts = []
        absolute = False
        if t.text == "::":
            absolute = True
            t = self.ident()
        if t.kind != "id":
            raise self.err(t, f"expected a type, got '{t.text}'")
        parts.append(t.text)
        while self.peek().text == "::":
            self.next()
            parts.append(self.ident().text)
        if for_const:
            raise self.err(t, "constants must have a primitive or string type")
        st = self.m.resolve_struct(parts, absolute, scope)
        if st is None:
            raise self.err(t, f"unknown type '{'::'.join(parts)}' (structs must be defined before use)")
        return st.dds_name, TypeRef("struct", struct=st)


class Model:
    def __init__(self, base_dir: str):
        self.base_dir = base_dir
        self.structs = []      # definition order
        self.consts = []
        self.files = []        # processed files, include order
        self._seen = set()

    # -- files --
    def load(self, path: str, include_dirs: list):
        path = os.path.realpath(path)
        if path in self._seen:
            return
        self._seen.add(path)
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
        fname = os.path.relpath(path, self.base_dir)
        body = []
        for no, line in enumerate(lines, 1):
            s = line.strip()
            if s.startswith("#"):
                m = re.match(r'#\s*include\s*[<"]([^">]+)[">]', s)
                if m:
                    inc = self.find_include(m.group(1), os.path.dirname(path), include_dirs)
                    if inc is None:
                        raise IdlError(f"{fname}:{no}: cannot find include '{m.group(1)}'")
                    self.load(inc, include_dirs)
                elif not re.match(r"#\s*(ifndef|define|endif|pragma)\b", s):
                    raise IdlError(f"{fname}:{no}: preprocessor directive not supported: {s}")
                body.append("")
            else:
                body.append(line)
        toks = tokenize("\n".join(body), fname)
        Parser(self, toks, fname).parse()
        self.files.append(path)

    @staticmethod
    def find_include(name: str, here: str, include_dirs: list):
        for d in [here] + include_dirs:
            p = os.path.join(d, name)
            if os.path.isfile(p):
                return p
        return None

    # -- symbols --
    def add_struct(self, st: Struct, tok: Tok):
        if any(s.dds_name == st.dds_name for s in self.structs):
            raise IdlError(f"{tok.file}:{tok.line}: struct {st.dds_name} defined twice")
        self.structs.append(st)

    def add_const(self, c: Const, tok: Tok):
        if any(x.name == c.name and x.scope == c.scope for x in self.consts):
            raise IdlError(f"{tok.file}:{tok.line}: constant {c.name} defined twice")
        self.consts.append(c)

    def resolve_struct(self, parts: list, absolute: bool, scope: tuple):
        scopes = [()] if absolute else [scope[:i] for i in range(len(scope), -1, -1)]
        for s in scopes:
            full = s + tuple(parts)
            for st in self.structs:
                if st.scope + (st.name,) == full:
                    return st
        return None

    def resolve_const(self, name: str, scope: tuple):
        for i in range(len(scope), -1, -1):
            for c in self.consts:
                if c.name == name and c.scope == scope[:i]:
                    return c
        return None

    # -- constant expressions --
    def eval_expr(self, toks: list, scope: tuple, where: Tok):
        ev = ExprEval(self, toks, scope, where)
        v = ev.expr()
        if ev.i != len(toks):
            raise IdlError(f"{where.file}:{where.line}: cannot evaluate expression near '{toks[ev.i].text}'")
        return v

    def int_expr(self, toks: list, scope: tuple, where: Tok) -> int:
        v = self.eval_expr(toks, scope, where)
        if isinstance(v, bool) or not isinstance(v, int):
            raise IdlError(f"{where.file}:{where.line}: expected an integer constant expression")
        return v

    def const_value(self, tref: TypeRef, toks: list, scope: tuple, where: Tok):
        if not toks:
            raise IdlError(f"{where.file}:{where.line}: constant without value")
        v = self.eval_expr(toks, scope, where)
        loc = f"{where.file}:{where.line}"
        if tref.kind == "string":
            if not isinstance(v, str) or toks[0].kind != "str":
                raise IdlError(f"{loc}: string constant needs a string literal")
            if tref.bound and len(v.encode()) > tref.bound:
                raise IdlError(f"{loc}: string constant longer than its bound")
            return " ".join(t.text for t in toks), v
        p = tref.prim
        if p == "boolean":
            if not isinstance(v, bool):
                raise IdlError(f"{loc}: boolean constant needs TRUE or FALSE")
            return ("TRUE" if v else "FALSE"), v
        if p == "char":
            if len(toks) != 1 or toks[0].kind != "chr":
                raise IdlError(f"{loc}: char constant needs a character literal")
            return toks[0].text, v
        if p in ("float", "double"):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise IdlError(f"{loc}: floating-point constant needs a number")
            if len(toks) == 1 and toks[0].kind == "num":
                text = toks[0].text.rstrip("dDfF")
            elif len(toks) == 2 and toks[0].text == "-" and toks[1].kind == "num":
                text = "-" + toks[1].text.rstrip("dDfF")
            else:
                text = repr(float(v))
            return text, float(v)
        # integers
        if isinstance(v, bool) or not isinstance(v, int):
            raise IdlError(f"{loc}: integer constant needs an integer value")
        lo, hi = INT_RANGES[p]
        if not lo <= v <= hi:
            raise IdlError(f"{loc}: value {v} out of range of {p}")
        return str(v), v


class ExprEval:
    """Precedence climbing over IDL constant expressions."""
    BINARY = [("|",), ("^",), ("&",), ("<<", ">>"), ("+", "-"), ("*", "/", "%")]

    def __init__(self, model: Model, toks: list, scope: tuple, where: Tok):
        self.m, self.toks, self.scope, self.where, self.i = model, toks, scope, where, 0

    def fail(self, msg):
        return IdlError(f"{self.where.file}:{self.where.line}: {msg}")

    def peek(self):
        return self.toks[self.i].text if self.i < len(self.toks) else None

    def expr(self, level: int = 0):
        if level == len(self.BINARY):
            return self.unary()
        v = self.binary_operand(level)
        while self.peek() in self.BINARY[level]:
            op = self.toks[self.i].text
            self.i += 1
            r = self.binary_operand(level)
            v = self.apply(op, v, r)
        return v

    def binary_operand(self, level):
        return self.expr(level + 1)

    def apply(self, op, a, b):
        if isinstance(a, (str, bool)) or isinstance(b, (str, bool)):
            raise self.fail(f"operator '{op}' needs numbers")
        if op in ("|", "^", "&", "<<", ">>", "%") and not (isinstance(a, int) and isinstance(b, int)):
            raise self.fail(f"operator '{op}' needs integers")
        if op == "|": return a | b
        if op == "^": return a ^ b
        if op == "&": return a & b
        if op == "<<": return a << b
        if op == ">>": return a >> b
        if op == "+": return a + b
        if op == "-": return a - b
        if op == "*": return a * b
        if op in ("/", "%"):
            if b == 0:
                raise self.fail("division by zero")
            if op == "%":
                return a % b
            return int(a / b) if isinstance(a, int) and isinstance(b, int) else a / b
        raise self.fail(f"unknown operator {op}")

    def unary(self):
        t = self.peek()
        if t in ("-", "+", "~"):
            self.i += 1
            v = self.unary()
            if isinstance(v, (str, bool)):
                raise self.fail(f"operator '{t}' needs a number")
            if t == "-": return -v
            if t == "+": return v
            if not isinstance(v, int):
                raise self.fail("operator '~' needs an integer")
            return ~v
        return self.primary()

    def primary(self):
        if self.i >= len(self.toks):
            raise self.fail("incomplete expression")
        t = self.toks[self.i]
        self.i += 1
        if t.text == "(":
            v = self.expr()
            if self.peek() != ")":
                raise self.fail("missing ')'")
            self.i += 1
            return v
        if t.kind == "num":
            s = t.text
            if s.lower().startswith("0x"):
                return int(s, 16)
            if re.fullmatch(r"\d+", s):
                if len(s) > 1 and s.startswith("0"):
                    return int(s, 8)
                return int(s)
            return float(s.rstrip("dDfF"))
        if t.kind == "str":
            parts = [t.text]
            while self.i < len(self.toks) and self.toks[self.i].kind == "str":
                parts.append(self.toks[self.i].text)
                self.i += 1
            return "".join(unescape(p[1:-1]) for p in parts)
        if t.kind == "chr":
            return unescape(t.text[1:-1])
        if t.text == "TRUE":
            return True
        if t.text == "FALSE":
            return False
        if t.kind == "id":
            c = self.m.resolve_const(t.text, self.scope)
            if c is None:
                raise self.fail(f"unknown constant '{t.text}'")
            return c.py_value
        raise self.fail(f"unexpected '{t.text}' in expression")


ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "0": "\0", "\\": "\\", "'": "'", '"': '"',
           "a": "\a", "b": "\b", "f": "\f", "v": "\v", "?": "?"}


def unescape(s: str) -> str:
    return re.sub(r"\\(x[0-9a-fA-F]{1,2}|.)",
                  lambda m: chr(int(m.group(1)[1:], 16)) if m.group(1)[0] == "x" and len(m.group(1)) > 1
                  else ESCAPES.get(m.group(1), m.group(1)), s)


# ---------------------------------------------------------------- code generation

def c_string(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif o < 0x20 or o == 0x7F:
            out.append(f"\\{o:03o}")
        elif o < 0x80:
            out.append(ch)
        else:
            # UTF-8 bytes as octal escapes keep the source ASCII.
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8"))
    out.append('"')
    return "".join(out)


def c_string_lines(s: str, indent: str) -> str:
    lines = s.split("\n")
    parts = [c_string(l + "\n") for l in lines[:-1]]
    if lines[-1]:
        parts.append(c_string(lines[-1]))
    return ("\n" + indent).join(parts) if parts else '""'


def elem_c_type(t: TypeRef) -> str:
    """C type of one element as idlc declares it (bounded strings as char[N+1])."""
    if t.kind == "prim":
        return PRIMITIVES[t.prim][1]
    if t.kind == "string":
        return f"char[{t.bound + 1}]" if t.bound else "char*"
    if t.kind == "struct":
        return t.struct.c_name
    raise AssertionError(t.kind)


def member_c_type(m: Member) -> str:
    """C type of a non-sequence member, arrays included, as a C++ type-id."""
    dims = "".join(f"[{d}]" for d in m.dims)
    t = m.type
    if t.kind == "string" and t.bound:
        return f"char{dims}[{t.bound + 1}]"
    return elem_c_type(t) + dims


def buffer_c_type(t: TypeRef) -> str:
    """Type of dds_sequence_*._buffer for a sequence of t."""
    if t.kind == "string" and t.bound:
        return f"char(*)[{t.bound + 1}]"
    return elem_c_type(t) + "*"


def kind_of(t: TypeRef) -> str:
    if t.kind == "prim":
        return PRIMITIVES[t.prim][0]
    if t.kind == "string":
        return "BoundedString" if t.bound else "String"
    return "Struct"


def idl_type_text(t: TypeRef, scope: tuple) -> str:
    if t.kind == "prim":
        return t.prim
    if t.kind == "string":
        return f"string<{t.bound}>" if t.bound else "string"
    if t.kind == "struct":
        return t.struct.name if t.struct.scope == scope else "::" + t.struct.dds_name
    inner = idl_type_text(t.elem, scope)
    if t.bound:
        return f"sequence<{inner}, {t.bound}>"
    return f"sequence<{inner} >" if inner.endswith(">") else f"sequence<{inner}>"


class Generator:
    def __init__(self, model: Model):
        self.m = model

    def constants_of(self, st: Struct) -> list:
        prefix = st.name + "_"
        return [c for c in self.m.consts if c.scope == st.scope and c.name.startswith(prefix)]

    def deps(self, st: Struct) -> list:
        """st and the structs it uses, each after its dependencies."""
        order, seen = [], set()

        def visit(s):
            if s.dds_name in seen:
                return
            seen.add(s.dds_name)
            for m in s.members:
                t = m.type.elem if m.type.kind == "sequence" else m.type
                if t.kind == "struct":
                    visit(t.struct)
            order.append(s)
        visit(st)
        return order

    def schema(self, st: Struct) -> str:
        out = []
        cur = ()
        for s in self.deps(st):
            if s.scope != cur:
                common = 0
                while common < min(len(cur), len(s.scope)) and cur[common] == s.scope[common]:
                    common += 1
                for _ in range(len(cur) - common):
                    out.append("};")
                for name in s.scope[common:]:
                    out.append(f"module {name} {{")
                cur = s.scope
            consts = self.constants_of(s)
            if consts:
                out.append("")
                for c in consts:
                    if c.doc:
                        out.append(f"// {c.doc}")
                    line = f"const {c.type_text} {c.name} = {c.value};"
                    out.append(f"{line}  // {c.note}" if c.note else line)
            out.append("")
            if s.doc:
                out.append(f"// {s.doc}")
            out.append(f"@final struct {s.name} {{")
            for m in s.members:
                dims = "".join(f"[{d}]" for d in m.dims)
                comment = (f"[{m.unit}] " if m.unit else "") + m.doc
                decl = f"  {idl_type_text(m.type, s.scope)} {m.name}{dims};"
                out.append(f"{decl}  // {comment.rstrip()}" if comment.strip() else decl)
            out.append("};")
        for _ in cur:
            out.append("};")
        return "\n".join(out).lstrip("\n") + "\n"

    def generate(self, headers: list, sources: list) -> str:
        o = []
        o.append("// Generated by idl/gen_reflection.py from " + ", ".join(sources) + ". Do not edit.")
        o.append('#include "dockline/reflect.hpp"')
        o.append("")
        for h in headers:
            o.append(f'#include "{h}"')
        o.append("")
        o.append("#include <cstddef>")
        o.append("#include <cstdint>")
        o.append("#include <type_traits>")
        o.append("#include <utility>")
        o.append("")
        o.append("namespace dockline::reflect {")
        o.append("namespace {")
        o.append("")
        o.append("// The field tables below assume that every sequence has the layout of dds_sequence_t.")
        o.append("static_assert(sizeof(dds_sequence_t) == sizeof(dds_sequence_octet));")
        o.append("")
        for st in self.m.structs:
            o.extend(self.struct_block(st))
        o.append("const TypeInfo* const k_all_types[] = {")
        for st in self.m.structs:
            o.append(f"    &type_{st.c_name},")
        o.append("};")
        o.append("")
        o.append("}  // namespace")
        o.append("")
        o.append("std::span<const TypeInfo* const> all_types() { return k_all_types; }")
        o.append("")
        o.append("}  // namespace dockline::reflect")
        return "\n".join(o) + "\n"

    def struct_block(self, st: Struct) -> list:
        c = st.c_name
        o = [f"// {st.dds_name} ({st.file}:{st.line})"]
        for m in st.members:
            t = m.type
            acc = f"std::declval<{c}&>().{m.name}"
            if t.kind == "sequence":
                n = 1
                for d in m.dims:
                    n *= d
                o.append(f"static_assert(sizeof({acc}) == {n} * sizeof(dds_sequence_t));")
                elem_acc = acc + "[0]" * len(m.dims)
                o.append(f"static_assert(std::is_same_v<decltype({elem_acc}._buffer), {buffer_c_type(t.elem)}>);")
            else:
                o.append(f"static_assert(std::is_same_v<decltype({acc}), {member_c_type(m)}>);")
        o.append(f"const Field fields_{c}[] = {{")
        for m in st.members:
            t = m.type
            is_seq = t.kind == "sequence"
            et = t.elem if is_seq else t
            n = 0
            if m.dims:
                n = 1
                for d in m.dims:
                    n *= d
            bound = et.bound if et.kind == "string" else 0
            stype = f"&type_{et.struct.c_name}" if et.kind == "struct" else "nullptr"
            o.append(f"    {{{c_string(m.name)}, Kind::{kind_of(et)}, offsetof({c}, {m.name}), {n}, "
                     f"{'true' if is_seq else 'false'}, {bound}, {stype}, {c_string(m.unit)}, {c_string(m.doc)}}},")
        o.append("};")
        consts = self.constants_of(st)
        if consts:
            o.append(f"const Constant constants_{c}[] = {{")
            for k in consts:
                o.append(f"    {{{c_string(k.name)}, {c_string(k.type_text)}, {c_string(k.value)}}},")
            o.append("};")
        o.append(f"const char schema_{c}[] =")
        o.append("    " + c_string_lines(self.schema(st), "    ") + ";")
        o.append(f"const TypeInfo type_{c} = {{")
        o.append(f"    {c_string(st.dds_name)}, {c_string(st.ros_name)}, {c_string(c)},")
        o.append(f"    sizeof({c}), &{c}_desc,")
        o.append(f"    std::span<const Field>(fields_{c}),")
        o.append(f"    std::span<const Constant>({'constants_' + c if consts else ''}),")
        o.append(f"    schema_{c},")
        o.append("};")
        o.append("")
        return o


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+", help="IDL files")
    ap.add_argument("-o", "--output", required=True, help="C++ file to write")
    ap.add_argument("--base-dir", required=True, help="root of the IDL include paths (idl/)")
    ap.add_argument("-I", "--include", action="append", default=[], help="more IDL include directories")
    ap.add_argument("--header", action="append", default=[],
                    help="header to include for the idlc C types (default: one per IDL file)")
    args = ap.parse_args(argv)

    base = os.path.realpath(args.base_dir)
    model = Model(base)
    try:
        for f in args.files:
            model.load(f, [base] + [os.path.realpath(d) for d in args.include])
        if not model.structs:
            raise IdlError("no structs found")
    except IdlError as e:
        print(f"gen_reflection.py: error: {e}", file=sys.stderr)
        return 1

    headers = args.header or [os.path.splitext(os.path.relpath(p, base))[0] + ".h" for p in model.files]
    sources = [os.path.relpath(p, base) for p in model.files]
    text = Generator(model).generate(headers, sources)

    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    tmp = args.output + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
