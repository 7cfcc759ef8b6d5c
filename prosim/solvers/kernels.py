"""The iterative kernels, compiled with jax in float64 (the same code runs on a GPU)."""
from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def _compiled(name):
    import jax
    import jax.numpy as jnp

    def jacobi(k, e, b):
        new = e + jnp.einsum("bij,jb->ib", k, b)
        return new, e + jnp.einsum("bij,jb->ib", k, new) - new

    def gauss_seidel(k, e, b):
        # one sweep, in place, patch by patch: B_i <- E_i + sum_j K_ij B_j (K_ii = 0)
        def body(i, b):
            return b.at[i].set(e[i] + jnp.einsum("bj,jb->b", k[:, i, :], b))
        b = jax.lax.fori_loop(0, b.shape[0], body, b)
        return b, e + jnp.einsum("bij,jb->ib", k, b) - b

    return jax.jit({"jacobi": jacobi, "gauss_seidel": gauss_seidel}[name])


def _call(name, *arrays):
    import jax
    with jax.enable_x64(True):
        out = _compiled(name)(*[np.asarray(a, dtype=np.float64) for a in arrays])
        return tuple(np.asarray(o) for o in out)


def jacobi_step(k, e, b):
    """One Jacobi step: (new radiosity (n, 3), its residual (n, 3)); k is (3, n, n)."""
    return _call("jacobi", k, e, b)


def gauss_seidel_step(k, e, b):
    """One Gauss-Seidel sweep: (new radiosity, its residual)."""
    return _call("gauss_seidel", k, e, b)
