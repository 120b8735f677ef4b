"""Array views that numba does not reference-count, for the kernels' inner loops.

numba counts references to every array it passes on: each view such as
``K[s]`` and each argument of a function it inlines costs an atomic increment
and decrement of the owner's count. In the time loops these came to 14 % of a
run (16 lock operations per stage, measured with ``perf`` on the hunting case
of the peer benchmark). A view made by ``borrowed`` has no owner record
(meminfo), so numba's counting of it, and of every view taken from it, does
nothing.

The price is the owner's lifetime: a borrowed view is valid only while the
array it was taken from is alive. A kernel therefore keeps the owners in
local variables that it uses again after the loop (``keep_alive``), and never
returns a borrowed view or stores it past the call.
"""

import numba
from numba.core import cgutils
from numba.extending import intrinsic

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)


@intrinsic
def borrowed(typingctx, array):
    """A view of ``array`` (any dtype, layout, dimensions) without its owner record: numba's
    reference counting skips it. Valid while ``array`` is alive (module docstring)."""
    def codegen(context, builder, signature, args):
        source = context.make_array(signature.args[0])(context, builder, value=args[0])
        view = context.make_array(signature.return_type)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(view, name, getattr(source, name))
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()
    return array(array), codegen


@numba.njit(cache=True)
def keep_alive(*owners):
    """A use of ``owners`` [arrays] after a loop on views borrowed from them: numba releases an
    array after its last use, so this one holds them to here."""
    return len(owners)
