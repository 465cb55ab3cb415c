"""A software prefetch for numba kernels: ``prefetch(a, i)``.

It asks the processor to start loading the cache line that holds ``a[i]`` (for a 2-D array, the
start of row i, ``a[i, 0]``) and returns at once; it changes no value, so results are
bit-identical with or without it. The event loop uses it where it knows early which scattered
rows it will read (a disk's neighbour list, its neighbours' rows), so that their cache misses
overlap instead of following one another.
LLVM's ``llvm.prefetch`` intrinsic (read, high locality, data cache); on a processor without a
prefetch instruction it compiles to nothing. No bounds check: an index outside the array only
prefetches an unrelated address, which is harmless.
"""
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _codegen(context, builder, signature, args):
    aryty = signature.args[0]
    ary = context.make_array(aryty)(context, builder, args[0])
    idx = [context.cast(builder, args[1], signature.args[1], types.intp)]
    idx += [context.get_constant(types.intp, 0)] * (aryty.ndim - 1)
    ptr = cgutils.get_item_pointer2(context, builder, data=ary.data,
                                    shape=cgutils.unpack_tuple(builder, ary.shape),
                                    strides=cgutils.unpack_tuple(builder, ary.strides),
                                    layout=aryty.layout, inds=idx, wraparound=False, boundscheck=False)
    i8p = ir.IntType(8).as_pointer()
    i32 = ir.IntType(32)
    fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
    # the name mangled for an i8 pointer, as LLVM versions with typed pointers need it; newer
    # ones, with opaque pointers, rename it to llvm.prefetch.p0 when they read the module
    fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
    builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
    return context.get_dummy_value()


@intrinsic
def prefetch(typingctx, arr, i):
    if isinstance(arr, types.Array) and arr.ndim in (1, 2) and isinstance(i, types.Integer):
        return types.void(arr, i), _codegen
    return None
