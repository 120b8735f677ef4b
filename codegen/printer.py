"""Python source for numba from sympy expressions, with common subexpressions eliminated."""

import sympy
from sympy.printing.pycode import PythonCodePrinter

from railsim.model.functions import HYPOT_FLOOR, ContactFlag, ContactTable, Guarded

HELPERS = f'''
@numba.njit(cache=True, inline="always")
def _safe_hypot(a, b):
    """sqrt(a^2 + b^2) + {HYPOT_FLOOR!r}: a / _safe_hypot(a, b) is 0 at the origin."""
    return math.sqrt(a * a + b * b) + {HYPOT_FLOOR!r}
'''

# The readers of the contact tables, for the models whose wheelsets run on them.
TABLE_HELPERS = '''
@numba.njit(cache=True, inline="always")
def _contact_locate(p, offset, w):
    """Where w [m] lies on the contact tables' grid at p[offset:] = n, w0, dw: (w - w0) / dw."""
    return (w - p[offset + 1]) / p[offset + 2]


@numba.njit(cache=True, inline="always")
def _contact_index(p, offset, s):
    """The grid interval of position s: i in [0, n - 2] (beyond the grid, the end interval)."""
    return min(max(int(math.floor(s)), 0), int(p[offset]) - 2)


@numba.njit(cache=True, inline="always")
def _contact_stride(p, offset, i):
    """The first datum of interval i: p[offset + 3 + i] is table 0's value at node i (the tables
    follow at strides of n, `_contact_size`)."""
    return offset + 3 + i


@numba.njit(cache=True, inline="always")
def _contact_size(p, offset, i):
    """n, the number of grid points of the contact tables (i: only to share it as i's companion)."""
    return int(p[offset])


@numba.njit(cache=True, inline="always")
def _contact_basis(p, offset, j, order, s, i):
    """Weight of node datum j (`_contact_node`) in a table's value (order 0) or its first or second
    derivative in w at grid position s on interval i: the C1 cubic Hermite basis (slopes scaled by
    dw), and beyond the grid the tangent at its end."""
    dw = p[offset + 2]
    t = s - i
    if t < 0.0 or t > 1.0:  # beyond the grid: the end node's tangent
        left = t < 0.0
        if (j == 0 and left) or (j == 2 and not left):
            return 1.0 if order == 0 else 0.0
        if (j == 1 and left) or (j == 3 and not left):
            if order == 0:
                return (t if left else t - 1.0) * dw
            return 1.0 if order == 1 else 0.0
        return 0.0
    if order == 0:
        h = ((2 * t - 3) * t * t + 1, ((t - 2) * t + 1) * t * dw, (3 - 2 * t) * t * t, (t - 1) * t * t * dw)
    elif order == 1:
        h = (6 * (t - 1) * t / dw, (3 * t - 4) * t + 1, -6 * (t - 1) * t / dw, (3 * t - 2) * t)
    else:
        h = ((12 * t - 6) / (dw * dw), (6 * t - 4) / dw, (6 - 12 * t) / (dw * dw), (6 * t - 2) / dw)
    return h[j]
'''


class NumbaPrinter(PythonCodePrinter):
    """Prints scalar expressions with ``math`` functions and the model's helpers."""

    def _print_Pow(self, expr, rational=False):
        # 1/x**n rather than x**(-n): numba raises ZeroDivisionError on 0.0**(-n), while
        # a division follows error_model="numpy" (inf) in a branch a Piecewise never takes.
        base, exponent = expr.as_base_exp()
        if exponent.is_Number and exponent < 0 and exponent != -1:
            return f"1/{self.parenthesize(sympy.Pow(base, -exponent, evaluate=False), 1000)}"
        return super()._print_Pow(expr, rational=rational)

    def _print_TableLocation(self, expr):
        return f"_contact_locate(p, TABLE_OFFSET, {self._print(expr.args[0])})"

    def _print_TableIndex(self, expr):
        return f"_contact_index(p, TABLE_OFFSET, {self._print(expr.args[0])})"

    def _print_TableStart(self, expr):
        return f"_contact_stride(p, TABLE_OFFSET, {self._print(expr.args[0])})"

    def _print_TableSize(self, expr):
        return f"_contact_size(p, TABLE_OFFSET, {self._print(expr.args[0])})"

    def _print_TableNode(self, expr):
        # Datum j of table k: the value (j = 0) and slope (1) at node i, the value (2) and slope (3)
        # at node i + 1; per table n values, then n slopes, after the first datum `start`.
        # The index is cast to unsigned: it is never negative, and numba then reads p without the
        # wraparound of negative indices (a compare and select per read, a third of the rhs on tables).
        k, j, start, n = expr.args
        return f"p[np.uint64({self._print(start)} + {2 * int(k) + int(j) % 2} * {self._print(n)} + {int(j) // 2})]"

    def _print_TableFlag(self, expr):
        column, start, n = expr.args
        return f"p[np.uint64({self._print(start)} + {int(column)} * {self._print(n)})]"

    def _print_TableBasis(self, expr):
        j, order, s, i = expr.args
        return f"_contact_basis(p, TABLE_OFFSET, {int(j)}, {int(order)}, {self._print(s)}, {self._print(i)})"

    def _print_Magnitude(self, expr):
        return f"abs({self._print(expr.args[0])})"

    def _print_SafeHypot(self, expr):
        return "_safe_hypot({}, {})".format(*(self._print(arg) for arg in expr.args))


class TableLocation(sympy.Function):
    """Printing only: the grid position s of w on the contact tables."""

    nargs = 1


class TableIndex(sympy.Function):
    """Printing only: the grid interval of position s."""

    nargs = 1


class TableStart(sympy.Function):
    """Printing only: where interval i's data begin in p."""

    nargs = 1


class TableSize(sympy.Function):
    """Printing only: n, the tables' number of points."""

    nargs = 1


class TableNode(sympy.Function):
    """Printing only: ``TableNode(k, j, start, n)``, node datum j of table k (`_print_TableNode`)."""

    nargs = 4


class TableFlag(sympy.Function):
    """Printing only: ``TableFlag(column, start, n)``, datum ``column`` at the first node of the interval."""

    nargs = 3


class TableBasis(sympy.Function):
    """Printing only: ``TableBasis(j, order, s, i)``, the interpolant's weight of node datum j."""

    nargs = 4


def _located(expr):
    """``expr`` with each contact table read ``ContactTable(k, order, w)`` written as the interpolant
    sum_j TableBasis(j, order, s, i) TableNode(k, j, i) at s = TableLocation(w), i = TableIndex(s):
    the location and the four weights are then common subexpressions of every table read at w."""
    def read(k, order, w):
        s = TableLocation(w)
        i = TableIndex(s)
        start, n = TableStart(i), TableSize(i)
        return sympy.Add(*(TableBasis(j, order, s, i) * TableNode(k, j, start, n) for j in range(4)))

    def flag(column, w):
        i = TableIndex(TableLocation(w))
        return TableFlag(column, TableStart(i), TableSize(i))

    return expr.replace(ContactTable, read).replace(ContactFlag, flag)


def _guards(inner, outputs):
    """``inner`` and ``outputs`` (lists of (target, expr)) with each ``Guarded(flag, expr)`` replaced by a
    local, and the guarded locals: list of (local, flag, expr). An intermediate that is a guarded
    expression whole is its own local (the saturation factors)."""
    whole = {expr: symbol for symbol, expr in inner if isinstance(expr, Guarded)}
    found = {}

    def local(flag, expr):
        key = Guarded(flag, expr)
        return found.setdefault(key, whole.get(key) or sympy.Symbol(f"guarded{len(found)}", real=True))

    named = [(symbol, expr.replace(Guarded, local)) for symbol, expr in inner if not isinstance(expr, Guarded)]
    outputs = [(target, expr.replace(Guarded, local)) for target, expr in outputs]
    for expr in whole:
        local(*(arg.replace(Guarded, local) for arg in expr.args))
    return named, outputs, [(symbol, *guarded.args) for guarded, symbol in found.items()]


def _users(temporaries, roots):
    """Which roots each temporary serves, directly or through later temporaries: {symbol: set of root
    labels}; ``roots`` (label, expr); cse's temporaries read only earlier ones."""
    users = {symbol: set() for symbol, _ in temporaries}
    for label, expr in roots:
        for symbol in expr.free_symbols & users.keys():
            users[symbol].add(label)
    for symbol, expr in reversed(temporaries):
        for other in expr.free_symbols & users.keys():
            users[other] |= users[symbol]
    return users


def _fixed_reads(exprs):
    """{ContactTable(k, order, w0): symbol ``table{k}_{order}``} for each table read at a fixed w0 in
    ``exprs`` (the linear model's, at the centre): read once, as an intermediate, the expressions
    reading it hold a symbol instead of the interpolant's sum, which keeps their cse small."""
    reads = {read for expr in exprs for read in expr.atoms(ContactTable) if not read.args[2].free_symbols}
    if len({read.args[2] for read in reads}) > 1:
        raise ValueError("the table reads at fixed points are at more than one point")
    return {read: sympy.Symbol(f"table{read.args[0]}_{read.args[1]}", real=True)
            for read in sorted(reads, key=lambda read: tuple(map(int, read.args[:2])))}


def _in_order(assignments):
    """``assignments`` (symbol, expr) reordered so that each follows the locals it reads; otherwise
    in their given order (cse's temporaries are in order already: they are unchanged)."""
    local = {symbol for symbol, _ in assignments}
    done, ordered = set(), []
    while assignments:
        waiting = []
        for symbol, expr in assignments:
            if expr.free_symbols & local <= done:
                ordered.append((symbol, expr))
                done.add(symbol)
            else:
                waiting.append((symbol, expr))
        if len(waiting) == len(assignments):
            raise ValueError(f"intermediates reading one another in a cycle: {[str(s) for s, _ in waiting]}")
        assignments = waiting
    return ordered


def _body(printer, temporaries, inner, flags, guarded, read_everywhere):
    """The lines assigning the temporaries, the intermediates and the guarded locals, each after what it
    reads; the guarded ones of each flag in one block, ``if flag != 0.0``, with the temporaries only
    they read (else the locals are 0).

    Parameters
    ----------
    temporaries, inner : list of (sympy.Symbol, sympy.Expr)
        cse's temporaries and the intermediates (reduced).
    flags : list of (sympy.Expr, sympy.Expr)
        Each flag and its reduced expression.
    guarded : list of (sympy.Symbol, sympy.Expr, sympy.Expr)
        Each guarded local, its flag, and its reduced expression.
    read_everywhere : list of sympy.Expr
        The reduced expressions evaluated unconditionally (intermediates, outputs, flags).
    """
    reduced_flag = dict(flags)
    guards = {}  # per reduced flag: its guarded locals' assignments
    for symbol, flag, expr in guarded:
        guards.setdefault(reduced_flag[flag], []).append((symbol, expr))
    roots = [(None, expr) for expr in read_everywhere]
    roots += [(flag, expr) for flag, block in guards.items() for _, expr in block]
    users = _users(temporaries, roots)
    blocks = {flag: [] for flag in guards}  # the temporaries only a block reads, then its locals
    for symbol, expr in temporaries:
        if len(users[symbol]) == 1 and None not in users[symbol]:
            blocks[next(iter(users[symbol]))].append((symbol, expr))
    for flag, block in guards.items():
        blocks[flag] += block
    sunk = {symbol for block in blocks.values() for symbol, _ in block}
    units = [(symbol, expr) for symbol, expr in temporaries if symbol not in sunk] + list(inner)
    owner, unit_blocks = {}, {}  # a block is one unit of the order: a symbol reading what it reads
    for k, (flag, block) in enumerate(blocks.items()):
        unit = sympy.Symbol(f"block{k}")
        defined = {symbol for symbol, _ in block}
        reads = set().union(flag.free_symbols, *(expr.free_symbols for _, expr in block)) - defined
        units.append((unit, sympy.Tuple(*sorted(reads, key=str))))
        unit_blocks[unit] = flag, block
        owner.update(dict.fromkeys(defined, unit))
    lines, original = [], dict(units)
    for symbol, _ in _in_order([(symbol, expr.xreplace(owner)) for symbol, expr in units]):
        if symbol not in unit_blocks:
            lines.append(f"    {symbol} = {printer.doprint(original[symbol])}")
            continue
        flag, block = unit_blocks[symbol]
        lines.append(f"    if {printer.doprint(flag)} != 0.0:  # the contact point carries load here")
        lines += [f"        {local} = {printer.doprint(expr)}" for local, expr in _in_order(block)]
        lines.append("    else:")
        lines += [f"        {local} = 0.0" for local, _ in guards[flag]]
    return lines


def function_source(name, args, docstring, assignments, sources, zero_fill=None, tail=(), intermediates=()):
    """Source of one ``numba.njit(cache=True)`` function filling ``out``.

    Parameters
    ----------
    name : str
    args : str
        The argument list, e.g. ``"t, x, v, p, u, out"``.
    docstring : str
    assignments : list of (str, sympy.Expr)
        Target (``"out[3]"``) and expression; zero expressions are skipped.
    sources : dict of sympy.Symbol to str
        Where each free symbol is read from (``"p[4]"``, ``"v"``).
    zero_fill : str, optional
        Statement run first where an entry is zero (``assignments`` lists every entry of ``out``),
        e.g. ``"out[:, :] = 0.0"`` for sparse outputs; a dense one is written whole without it.
    tail : sequence of str
        Lines run last, indented as given (e.g. a loop reading the assigned locals).
    intermediates : sequence of (sympy.Symbol, sympy.Expr)
        Locals assigned before ``assignments``, which may read them (``codegen.chain``).

    Returns
    -------
    str
    """
    printer = NumbaPrinter({"fully_qualified_modules": True, "standard": "python3"})
    nonzero = [(target, expr) for target, expr in assignments if expr != 0]
    fixed = _fixed_reads([expr for _, expr in intermediates] + [expr for _, expr in nonzero])
    nonzero = [(target, _located(expr.xreplace(fixed))) for target, expr in nonzero]
    inner = [(symbol, _located(read)) for read, symbol in fixed.items()]
    inner += [(symbol, _located(expr.xreplace(fixed))) for symbol, expr in intermediates]
    inner, nonzero, guarded = _guards(inner, nonzero)
    flags = list(dict.fromkeys(flag for _, flag, _ in guarded))
    every = inner + nonzero + [(None, flag) for flag in flags] + [(symbol, expr) for symbol, _, expr in guarded]
    temporaries, reduced = sympy.cse([expr for _, expr in every], symbols=sympy.numbered_symbols("c"),
                                     order="canonical")
    names = {symbol for symbol, _ in inner} | {symbol for symbol, _, _ in guarded}
    used = set().union(*(expr.free_symbols for _, expr in every)) - names
    # Table reads are sums of four products: fused multiply-adds ("contract") take a quarter off the
    # rhs on tables; no other fastmath assumption (NaN and inf keep their meaning).
    reads_tables = any(expr.has(TableNode) for _, expr in inner + nonzero)
    options = 'error_model="numpy", fastmath={"contract"}' if reads_tables else 'error_model="numpy"'
    lines = [f"@numba.njit(cache=True, {options})", f"def {name}({args}):",
             f'    """{docstring}"""']
    for symbol, source in sources.items():
        if symbol in used and source != str(symbol):
            lines.append(f"    {symbol} = {source}")
    n_inner, n_out, n_flags = len(inner), len(nonzero), len(flags)
    lines += _body(printer, temporaries, list(zip((symbol for symbol, _ in inner), reduced)),
                   list(zip(flags, reduced[n_inner + n_out:n_inner + n_out + n_flags])),
                   [(symbol, flag, expr) for (symbol, flag, _), expr in zip(guarded, reduced[n_inner + n_out + n_flags:])],
                   reduced[:n_inner + n_out + n_flags])
    if zero_fill and not (assignments and len(nonzero) == len(assignments)):
        lines.append(f"    {zero_fill}")
    for (target, _), expr in zip(nonzero, reduced[n_inner:n_inner + n_out]):
        lines.append(f"    {target} = {printer.doprint(expr)}")
    lines.extend(f"    {line}" for line in tail)
    unknown = used - set(sources)
    if unknown:
        raise ValueError(f"{name}: no source for symbols {sorted(map(str, unknown))}")
    return "\n".join(lines) + "\n"
