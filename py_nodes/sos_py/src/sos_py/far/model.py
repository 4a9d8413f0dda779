"""Per-object GMMs over blob descriptors, stored as versioned npz files (papers 002 III-B, 001 III-C).

A :class:`FarModel` holds, for one descriptor:

* the standardization and PCA fitted on the training vectors of all objects,
* one Gaussian mixture per object (number of components chosen by BIC), as plain arrays so that
  scoring is one vectorized pass over every component of every object,
* a temperature that turns log-likelihoods into calibrated per-query probabilities,
* the training vectors with their orientations (pose from the nearest one) and a small
  dictionary of normalized images per object and orientation (chamfer refinement, ``pose.py``).

Files are ``np.savez_compressed`` with ``allow_pickle=False``; metadata and provenance are one
JSON string inside. Loading checks the format version and every array's shape, and each error
names the file.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMAT = "sos_far_model"
VERSION = 1


class ModelError(RuntimeError):
    """A model file is missing, corrupt or does not match what the caller needs."""


class UnknownQueryError(ValueError):
    """A query names an object the model does not know."""


@dataclass
class FarModel:
    descriptor: str
    objects: list[str]
    feat_mean: np.ndarray            # (D,)
    feat_scale: np.ndarray           # (D,) 1 where the descriptor is not standardized
    pca_components: np.ndarray       # (k, D)
    comp_object: np.ndarray          # (C,) object index of each mixture component
    comp_logw: np.ndarray            # (C,) log weight within its object
    comp_mean: np.ndarray            # (C, k)
    comp_prec_chol: np.ndarray       # (C, k, k) Cholesky factor of the precision (sklearn's)
    temperature: float = 1.0
    train_vectors: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.float32))
    train_object: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    train_yaw: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    dict_object: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    dict_yaw: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    dict_images: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0), np.uint8))
    dict_masks: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0), np.uint8))
    provenance: dict = field(default_factory=dict)

    def __post_init__(self):
        self._index = {name: i for i, name in enumerate(self.objects)}
        # components grouped by object, so one reduceat gives every object's mixture
        order = np.argsort(self.comp_object, kind="stable")
        for name in ("comp_object", "comp_logw", "comp_mean", "comp_prec_chol"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        C = len(self.comp_object)
        k = self.comp_mean.shape[1] if self.comp_mean.ndim == 2 and C else 0
        self._starts = np.searchsorted(self.comp_object, np.arange(len(self.objects)))
        if k:
            diag = np.diagonal(self.comp_prec_chol, axis1=1, axis2=2)
            self._comp_const = self.comp_logw + np.log(diag).sum(axis=1) - 0.5 * k * math.log(2 * math.pi)
            # z @ L_c for every component c in one matmul: (k, C*k)
            self._l_cat = np.ascontiguousarray(self.comp_prec_chol.transpose(1, 0, 2).reshape(k, C * k))
            self._mu_l = np.einsum("ck,ckj->cj", self.comp_mean, self.comp_prec_chol).reshape(C * k)
            self._proj = np.ascontiguousarray((self.pca_components / self.feat_scale[None]).T)
            self._proj_off = (self.feat_mean / self.feat_scale) @ self.pca_components.T

    # -----------------------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        return int(self.pca_components.shape[0])

    def object_index(self, names) -> np.ndarray:
        """Indices of query names; an unknown name raises UnknownQueryError listing known ones."""
        bad = [n for n in names if n not in self._index]
        if bad:
            raise UnknownQueryError(f"unknown quer{'y' if len(bad) == 1 else 'ies'} "
                                    f"{', '.join(map(repr, bad))}; the model knows: {', '.join(self.objects)}")
        return np.array([self._index[n] for n in names], dtype=int)

    def project(self, feats: np.ndarray) -> np.ndarray:
        """Descriptor(s) (..., D) -> PCA space (..., k)."""
        f = np.asarray(feats, dtype=np.float64)
        if f.shape[-1] != self.feat_mean.shape[0]:
            raise ModelError(f"feature has {f.shape[-1]} values, model '{self.descriptor}' expects "
                             f"{self.feat_mean.shape[0]}")
        return f @ self._proj - self._proj_off

    def log_likelihood(self, z: np.ndarray) -> np.ndarray:
        """Per-object GMM log-likelihoods of PCA vectors z (N, k) -> (N, n_objects)."""
        z = np.atleast_2d(z)
        n, k = z.shape
        y = (z @ self._l_cat - self._mu_l).reshape(n, -1, k)       # whitened residuals (N, C, k)
        comp = self._comp_const - 0.5 * np.einsum("ncj,ncj->nc", y, y)
        m = np.maximum.reduceat(comp, self._starts, axis=1)
        s = np.add.reduceat(np.exp(comp - m[:, self.comp_object]), self._starts, axis=1)
        return m + np.log(s)

    def posterior(self, loglik: np.ndarray, temperature: float | None = None) -> np.ndarray:
        """P(object | blob) over all model objects (uniform prior), tempered log-likelihoods."""
        t = self.temperature if temperature is None else temperature
        a = np.atleast_2d(loglik) / t
        e = np.exp(a - a.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def existence(self, post: np.ndarray) -> np.ndarray:
        """P(E_q | I) for every object from the posterior: q against a typical other object.

        E_q is binary with the papers' implicit prior of 1/2 (their eq. 4 has no prior term), so
        its odds are the likelihood of q over the mean likelihood of the others:
        logit P(E_q | I) = logit P(q | I) + log(N - 1). Two look-alikes that share a view's
        posterior 50/50 both keep P(E) > 1/2, instead of both being driven to 0 by fusion.
        """
        n = post.shape[-1]
        p = np.clip(post, 1e-300, 1.0 - 1e-16)
        lo = np.log(p) - np.log1p(-p) + np.log(max(n - 1, 1))
        return 1.0 / (1.0 + np.exp(-np.clip(lo, -700, 700)))

    def scores(self, feats: np.ndarray, queries=None, mode: str = "existence") -> np.ndarray:
        """Per-query scores of descriptor(s) (N, n_queries): ``existence`` P(E_q | I) (default,
        what the belief fuses) or ``posterior`` P(q | I) over every object the model knows.
        Both are against all model objects, so a blob that is none of the queries scores low."""
        post = self.posterior(self.log_likelihood(self.project(feats)))
        if mode == "existence":
            post = self.existence(post)
        elif mode != "posterior":
            raise ValueError(f"unknown score mode '{mode}' (existence, posterior)")
        if queries is None:
            return post
        return post[:, self.object_index(list(queries))]

    def nearest_training(self, z: np.ndarray, obj: int) -> tuple[np.ndarray, np.ndarray]:
        """For one PCA vector: the dictionary yaws of object ``obj`` and, per yaw, the distance to
        the nearest training vector at that yaw (pose from far, papers 002 III-B, 000 3.4)."""
        sel = self.train_object == obj
        vecs, yaws = self.train_vectors[sel], self.train_yaw[sel]
        d = np.sqrt(((vecs - z[None]) ** 2).sum(axis=1))
        uy = np.unique(yaws)
        best = np.array([d[yaws == y].min() for y in uy])
        return uy, best

    # -----------------------------------------------------------------------------------------
    def save(self, path) -> None:
        path = Path(path)
        meta = {"format": FORMAT, "version": VERSION, "descriptor": self.descriptor,
                "objects": self.objects, "temperature": self.temperature,
                "provenance": self.provenance}
        arrays = {k: getattr(self, k) for k in _ARRAYS}
        path.parent.mkdir(parents=True, exist_ok=True)
        # np.savez adds .npz to names without it; write exactly where the user asked
        with open(path, "wb") as f:
            np.savez_compressed(f, meta=np.array(json.dumps(meta)), **arrays)


_ARRAYS = ("feat_mean", "feat_scale", "pca_components", "comp_object", "comp_logw", "comp_mean",
           "comp_prec_chol", "train_vectors", "train_object", "train_yaw", "dict_object", "dict_yaw",
           "dict_images", "dict_masks")


def resolve(path) -> Path:
    """A relative model path is taken from the current directory, else as the YAML names it
    (py_nodes/sos_py/models/far_library.npz: in the sos_py package, source or install space;
    nodes run in ~/.ros)."""
    path = Path(path).expanduser()
    if path.is_absolute() or path.exists():
        return path
    try:
        from sos_py.common.config import data_path
        cand = data_path(path)
    except RuntimeError:
        return path
    return cand if cand.exists() else path


def load(path, descriptor: str | None = None) -> FarModel:
    """Load a model file; ModelError names the file when it is missing, corrupt or mismatched."""
    path = resolve(path)
    if not path.is_file():
        raise ModelError(f"far model file {path} does not exist (make one with ./sos train far)")
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in _ARRAYS}
    except KeyError as e:
        raise ModelError(f"far model file {path} lacks the entry {e}: not a sos far model or corrupt") from None
    except (OSError, ValueError, EOFError, json.JSONDecodeError) as e:
        raise ModelError(f"far model file {path} is corrupt or not an npz model: {e}") from None
    except Exception as e:  # zipfile.BadZipFile and friends
        raise ModelError(f"far model file {path} is corrupt: {type(e).__name__}: {e}") from None
    if meta.get("format") != FORMAT:
        raise ModelError(f"{path} is not a sos far model (format {meta.get('format')!r})")
    if meta.get("version") != VERSION:
        raise ModelError(f"far model file {path} has version {meta.get('version')}, this code reads "
                         f"version {VERSION}: retrain with ./sos train far")
    if descriptor is not None and meta.get("descriptor") != descriptor:
        raise ModelError(f"far model file {path} uses descriptor {meta.get('descriptor')!r}, "
                         f"expected {descriptor!r}")
    objs = list(meta.get("objects", []))
    D, k = arrays["feat_mean"].shape[0], arrays["pca_components"].shape[0]
    C = arrays["comp_object"].shape[0]
    checks = [
        (arrays["feat_scale"].shape == (D,), "feat_scale"),
        (arrays["pca_components"].shape == (k, D), "pca_components"),
        (arrays["comp_logw"].shape == (C,), "comp_logw"),
        (arrays["comp_mean"].shape == (C, k), "comp_mean"),
        (arrays["comp_prec_chol"].shape == (C, k, k), "comp_prec_chol"),
        (C > 0 and set(np.unique(arrays["comp_object"]).tolist()) == set(range(len(objs))), "comp_object"),
        (arrays["train_vectors"].ndim == 2 and arrays["train_vectors"].shape[1] == k, "train_vectors"),
        (len(arrays["train_object"]) == len(arrays["train_vectors"]) == len(arrays["train_yaw"]), "train_object"),
        (len(arrays["dict_object"]) == len(arrays["dict_yaw"]) == len(arrays["dict_images"])
         == len(arrays["dict_masks"]), "dict_images"),
    ]
    for ok, name in checks:
        if not ok:
            raise ModelError(f"far model file {path} is inconsistent: bad '{name}' array")
    for name in _ARRAYS:
        a = arrays[name]
        if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            raise ModelError(f"far model file {path} is corrupt: '{name}' has NaN/inf")
    return FarModel(descriptor=meta["descriptor"], objects=objs, temperature=float(meta["temperature"]),
                    provenance=meta.get("provenance", {}), **arrays)
