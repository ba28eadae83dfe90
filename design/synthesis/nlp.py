"""The screened NLP as a CasADi callback: IPOPT sees an ordinary NLP on the selected
margins while each evaluation is one compiled call over the whole grid."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.synthesis.grid_functions import Evaluation, GridFunctions




class ScreenedNLP(ca.Callback):
    """The NLP on a set of margins (``selected``: families x poses, boolean) as a CasADi
    function of the scaled variables with its exact Jacobian: ``z -> (means, g)`` with
    ``g`` the home assembly's conditions and the selected margins. IPOPT sees an ordinary
    NLP while each evaluation is one compiled call over the whole grid (cached per design).
    With a trajectory objective the input is ``(z, s)``, ``s`` the epigraph bound in units
    of ``scale`` (the start's value: IPOPT's tolerances are absolute, and a peak torque of
    0.016 N m would otherwise be minimised only to 1e-6 of itself), and ``g`` adds
    ``s - value / scale`` at the ``selected_epigraph`` values (rows x samples)."""

    def __init__(self, fn: GridFunctions, selected: np.ndarray, selected_epigraph: np.ndarray | None = None, scale: float = 1.0):
        ca.Callback.__init__(self)
        self.fn, self.selected, self.scale = fn, np.asarray(selected, dtype=bool), scale
        self.selected_epigraph = None if selected_epigraph is None else np.asarray(selected_epigraph, dtype=bool)
        self.nx = fn.nz + (0 if self.selected_epigraph is None else 1)
        self.ng = fn.n_roots + int(self.selected.sum()) + (0 if self.selected_epigraph is None else int(self.selected_epigraph.sum()))
        self._jacobian: ca.Callback | None = None
        self.construct("screened_design_nlp", {"enable_fd": False})

    def g_of(self, e: Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g`` and its Jacobian in ``x`` (the scaled variables, then ``s`` if any)."""
        g = [e.roots, e.margins[self.selected]]
        dg = [e.d_roots, e.d_margins[self.selected]]
        if self.selected_epigraph is not None:
            assert e.epigraph is not None and e.d_epigraph is not None
            g.append(x[-1] - e.epigraph[self.selected_epigraph] / self.scale)
            dg.append(-e.d_epigraph[self.selected_epigraph] / self.scale)
            dg = [np.hstack([d, np.zeros((d.shape[0], 1))]) for d in dg]
            dg[-1][:, -1] = 1.0
        return np.concatenate(g), np.vstack(dg)

    def _evaluate(self, arg: ca.DM) -> tuple[Evaluation, np.ndarray]:
        x = np.asarray(arg).ravel()
        return self.fn.evaluate(x[: self.fn.nz]), x

    def d_means(self, e: Evaluation) -> np.ndarray:
        if self.selected_epigraph is None:
            return e.d_means
        return np.hstack([e.d_means, np.zeros((e.d_means.shape[0], 1))])

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 2

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.nx, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.fn.n_means, 1) if i == 0 else ca.Sparsity.dense(self.ng, 1)

    def eval(self, arg: Sequence[ca.DM]) -> list:
        e, x = self._evaluate(arg[0])
        return [ca.DM(e.means), ca.DM(self.g_of(e, x)[0])]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: Sequence[str], onames: Sequence[str], opts: Mapping[str, Any]) -> ca.Function:
        outer = self

        class Jacobian(ca.Callback):
            def __init__(self) -> None:
                ca.Callback.__init__(self)
                self.construct(name, {"enable_fd": False})

            def get_n_in(self) -> int:
                return 3

            def get_n_out(self) -> int:
                return 2

            def get_sparsity_in(self, i: int) -> ca.Sparsity:
                return [ca.Sparsity.dense(outer.nx, 1), ca.Sparsity.dense(outer.fn.n_means, 1), ca.Sparsity.dense(outer.ng, 1)][i]

            def get_sparsity_out(self, i: int) -> ca.Sparsity:
                return ca.Sparsity.dense(outer.fn.n_means, outer.nx) if i == 0 else ca.Sparsity.dense(outer.ng, outer.nx)

            def eval(self, arg: Sequence[ca.DM]) -> list:
                e, x = outer._evaluate(arg[0])
                return [ca.DM(outer.d_means(e)), ca.DM(outer.g_of(e, x)[1])]

        self._jacobian = Jacobian()  # kept alive: CasADi holds only a reference
        return self._jacobian
