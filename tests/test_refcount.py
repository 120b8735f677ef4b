"""Views that numba does not reference-count (railsim.refcount)."""

import numba
import numpy as np
from numba.core import cgutils
from numba.extending import intrinsic

from railsim.numba_cache import KERNEL
from railsim.refcount import borrowed, keep_alive


@numba.njit
def _write_through_borrowed(owner):
    view = borrowed(owner)
    rows = view[1:]
    for i in range(rows.shape[0]):
        rows[i, :] = i + 1.0
    total = 0.0
    for value in view.ravel():
        total += value
    keep_alive(owner)
    return total, view.shape[0], view.shape[1]


@intrinsic
def _meminfo_is_null(typingctx, array):
    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        return builder.icmp_unsigned("==", view.meminfo, cgutils.get_null_value(view.meminfo.type))
    return numba.types.boolean(array), codegen


@numba.njit
def _null_records(owner):
    view = borrowed(owner)
    result = (_meminfo_is_null(owner), _meminfo_is_null(view), _meminfo_is_null(view[0]))
    keep_alive(owner)
    return result


def test_a_borrowed_view_is_the_owners_memory():
    """Writes through a borrowed view and its slices land in the owner; shape and values agree."""
    owner = np.zeros((3, 4))
    total, rows, columns = _write_through_borrowed(owner)
    np.testing.assert_array_equal(owner, [[0.0] * 4, [1.0] * 4, [2.0] * 4])
    assert (rows, columns) == (3, 4)
    assert total == 12.0  # 4 x 1 + 4 x 2, read back through the view


def test_a_borrowed_view_and_its_slices_have_no_owner_record():
    """The owner (an array from Python) has numba's owner record; the view and its rows have none,
    so numba's reference counting skips them."""
    assert _null_records(np.zeros((2, 3))) == (False, True, True)


def test_a_module_with_an_intrinsic_counts_for_the_cache_digest():
    """An intrinsic compiles into its callers like an inlined kernel: its file must name the cache."""
    assert KERNEL.search(b"\n@intrinsic\ndef borrowed(typingctx, array):\n")
    assert KERNEL.search(b"\n@numba.njit(cache=True)\ndef f():\n")
    assert not KERNEL.search(b"\ndef plain():\n")
