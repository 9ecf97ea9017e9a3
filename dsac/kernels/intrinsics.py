"""Hand-written LLVM intrinsics of the kernels, with the pure-Python stand-ins that
NUMBA_DISABLE_JIT=1 runs: an explicit fused multiply-add and a 4-wide Horner evaluation."""

from __future__ import annotations

from numba import config as _numba_config

NCHEB = 8  # coefficients per polynomial of _horner4 (the coefficient table's degree 7 + 1)


def _horner4_py(q, o, u):
    """Four interleaved polynomials of degree NCHEB - 1 at u: coefficient j of polynomial f at
    q[o + 4 j + f]. Returns their four values (Horner)."""
    r = [q[o + 4 * (NCHEB - 1) + f] for f in range(4)]
    for j in range(NCHEB - 2, -1, -1):
        for f in range(4):
            r[f] = r[f] * u + q[o + 4 * j + f]
    return r[0], r[1], r[2], r[3]


def _fma_py(a, b, c):
    """a * b + c (rounded twice: the plain-Python stand-in of :func:`_fma`)."""
    return a * b + c


if _numba_config.DISABLE_JIT:
    _horner4 = _horner4_py
    _fma = _fma_py
else:
    from llvmlite import ir as _ir
    from numba.core import cgutils as _cgutils
    from numba.core import types as _types
    from numba.core.extending import intrinsic as _intrinsic

    @_intrinsic
    def _horner4(typingctx, q, o, u):
        """:func:`_horner4_py` on 4-wide vectors: the four polynomials share one vector load
        and one fused multiply-add per degree (numba does not vectorise the scalar form; a
        stage's table lookup drops from ~22 to ~6 ns)."""
        sig = _types.UniTuple(_types.float64, 4)(q, o, u)

        def codegen(context, builder, signature, args):
            qv, ov, uv = args
            base = context.make_array(signature.args[0])(context, builder, qv).data
            v4 = _ir.VectorType(_ir.DoubleType(), 4)
            fma = _cgutils.get_or_insert_function(builder.module,
                                                  _ir.FunctionType(v4, [v4, v4, v4]),
                                                  "llvm.fma.v4f64")
            i32 = _ir.IntType(32)
            uvec = _cgutils.get_null_value(v4)
            for k in range(4):
                uvec = builder.insert_element(uvec, uv, _ir.Constant(i32, k))

            def load(j):
                ptr = builder.gep(base, [builder.add(ov, _ir.Constant(ov.type, 4 * j))])
                return builder.load(builder.bitcast(ptr, v4.as_pointer()), align=8)

            acc = load(NCHEB - 1)
            for j in range(NCHEB - 2, -1, -1):
                acc = builder.call(fma, [acc, uvec, load(j)])
            vals = [builder.extract_element(acc, _ir.Constant(i32, k)) for k in range(4)]
            return context.make_tuple(builder, signature.return_type, vals)

        return sig, codegen

    @_intrinsic
    def _fma(typingctx, a, b, c):
        """a * b + c rounded once (llvm.fma.f64). Explicit, so the bits never depend on how
        numba inlines or LLVM optimises a kernel: letting LLVM contract multiply-adds itself
        (fastmath "contract") gave a process that loaded the numba cache other bits than the
        process that compiled it (tests/kernels/test_compile_order.py)."""
        sig = _types.float64(_types.float64, _types.float64, _types.float64)

        def codegen(context, builder, signature, args):
            f64 = _ir.DoubleType()
            fma = _cgutils.get_or_insert_function(builder.module,
                                                  _ir.FunctionType(f64, [f64, f64, f64]),
                                                  "llvm.fma.f64")
            return builder.call(fma, list(args))

        return sig, codegen

