"""The enrolled object's far entry: descriptors of its views at the distances the frames cover
plus synthetic far views, and one more GMM in the existing far model's PCA space.

Synthetic far views: a near view seen from ``d_view`` shrinks by ``d_view / d`` at a distance
``d`` drawn in ``far_distances`` (INTER_AREA, the mask by area > 1/2), then the far module's
lighting gain, blur and noise (``far.features.jitter``, ``config/far.yaml`` ``train:``). The
model's PCA, other objects and temperature are kept: the new object is a one-vs-rest addition
(``with_object``), so enrolling does not retrain the built-in objects' GMMs.
"""
from __future__ import annotations

import datetime as _dt

import cv2
import numpy as np

from sos_py.far import features as F
from sos_py.far.model import FarModel
from sos_py.far.pose import DICT_SIZE, normalize_crop
from sos_py.far.train import LIBRARY_CONFIG, TrainConfig, _fit_gmm, _full_chol


def crop(rgb: np.ndarray, mask: np.ndarray, margin: int = 2) -> tuple[np.ndarray, np.ndarray]:
    ys, xs = np.nonzero(mask)
    y0, y1 = max(0, ys.min() - margin), min(mask.shape[0], ys.max() + margin + 1)
    x0, x1 = max(0, xs.min() - margin), min(mask.shape[1], xs.max() + margin + 1)
    return rgb[y0:y1, x0:x1], mask[y0:y1, x0:x1].astype(np.uint8)


def shrink(rgb, mask, scale: float):
    h, w = mask.shape
    size = (max(2, int(round(w * scale))), max(2, int(round(h * scale))))
    small = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
    m = cv2.resize(mask.astype(np.float32), size, interpolation=cv2.INTER_AREA) > 0.5
    return small, m.astype(np.uint8)


def far_views(views, cfg: TrainConfig, rng: np.random.Generator, n_synthetic: int = 6,
              far_distances=(3.0, 8.0)):
    """(descriptors (N, D), yaw (N,), distances (N,), dictionary {yaw bin: (gray, mask)})."""
    X, yaw, dist, skipped = [], [], [], 0
    best: dict = {}
    for v in views:
        rgb, m = crop(v.frame.rgb, v.mask)
        b = int(v.azimuth_deg // 30) * 30.0
        if m.sum() > best.get(b, (0,))[0]:
            best[b] = (int(m.sum()), rgb, m)
        samples = [(rgb, m, v.distance_m)]
        for _ in range(n_synthetic):
            d = rng.uniform(max(far_distances[0], v.distance_m), far_distances[1])
            samples.append((*shrink(rgb, m, v.distance_m / d), d))
        for img, mask, d in samples:
            img = F.jitter(img, rng, cfg.gain, cfg.blur_sigma_max, cfg.noise_sigma)
            try:
                X.append(F.describe(img, mask, cfg.descriptor))
            except F.FeatureError:
                skipped += 1
                continue
            yaw.append(v.azimuth_deg)
            dist.append(d)
    dictionary = {}
    for b, (_, rgb, m) in best.items():
        try:
            dictionary[b] = normalize_crop(rgb, m, DICT_SIZE)
        except F.FeatureError:
            continue
    if not X:
        raise ValueError("no far descriptor could be computed from the captured views (masks too small)")
    return np.array(X), np.array(yaw, np.float32), np.array(dist, np.float32), dictionary, skipped


def without_object(model: FarModel, name: str) -> FarModel:
    """The model with ``name`` taken out (for --replace); the same model when it lacks it."""
    if name not in model.objects:
        return model
    i = model.objects.index(name)
    remap = np.array([j - (j > i) for j in range(len(model.objects))])
    kc, kt, kd = model.comp_object != i, model.train_object != i, model.dict_object != i
    return FarModel(
        descriptor=model.descriptor, objects=[o for o in model.objects if o != name],
        feat_mean=model.feat_mean, feat_scale=model.feat_scale, pca_components=model.pca_components,
        comp_object=remap[model.comp_object[kc]], comp_logw=model.comp_logw[kc],
        comp_mean=model.comp_mean[kc], comp_prec_chol=model.comp_prec_chol[kc],
        temperature=model.temperature, train_vectors=model.train_vectors[kt],
        train_object=remap[model.train_object[kt]].astype(np.int32), train_yaw=model.train_yaw[kt],
        dict_object=remap[model.dict_object[kd]].astype(np.int32), dict_yaw=model.dict_yaw[kd],
        dict_images=model.dict_images[kd], dict_masks=model.dict_masks[kd],
        provenance={**model.provenance, "removed": model.provenance.get("removed", []) + [name]})


def with_object(model: FarModel, name: str, X, yaw, dictionary: dict, cfg: TrainConfig,
                provenance: dict) -> tuple[FarModel, int]:
    """``model`` plus a GMM of ``name`` fitted on descriptors X in its PCA space."""
    model = without_object(model, name)
    Z = model.project(X)
    g = _fit_gmm(Z, cfg)
    i = len(model.objects)
    keys = sorted(dictionary)
    enrolled = dict(model.provenance.get("enrolled", {}))
    enrolled[name] = {**provenance, "created_utc": _dt.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
                      "n_views": int(len(X)), "components": int(g.n_components)}
    k = model.dim
    out = FarModel(
        descriptor=model.descriptor, objects=model.objects + [name], feat_mean=model.feat_mean,
        feat_scale=model.feat_scale, pca_components=model.pca_components,
        comp_object=np.concatenate([model.comp_object, np.full(g.n_components, i, np.int32)]),
        comp_logw=np.concatenate([model.comp_logw, np.log(g.weights_)]),
        comp_mean=np.concatenate([model.comp_mean, g.means_]),
        comp_prec_chol=np.concatenate([model.comp_prec_chol, _full_chol(g, k)]),
        temperature=model.temperature,
        train_vectors=np.concatenate([model.train_vectors, Z.astype(np.float32)]),
        train_object=np.concatenate([model.train_object, np.full(len(Z), i, np.int32)]),
        train_yaw=np.concatenate([model.train_yaw, yaw.astype(np.float32)]),
        dict_object=np.concatenate([model.dict_object, np.full(len(keys), i, np.int32)]),
        dict_yaw=np.concatenate([model.dict_yaw, np.array(keys, np.float32)]),
        dict_images=np.concatenate([model.dict_images, np.array([dictionary[b][0] for b in keys], np.uint8)
                                    .reshape(-1, DICT_SIZE, DICT_SIZE)]),
        dict_masks=np.concatenate([model.dict_masks, np.array([dictionary[b][1] for b in keys], np.uint8)
                                   .reshape(-1, DICT_SIZE, DICT_SIZE)]),
        provenance={**{k_: v for k_, v in model.provenance.items() if k_ != "removed"}, "enrolled": enrolled})
    return out, int(g.n_components)


def enroll_far(model: FarModel, name: str, views, provenance: dict, seed: int = 0) -> tuple[FarModel, dict]:
    """Far views of the captured object and the model that knows it; the report's figures."""
    cfg = TrainConfig.from_yaml(**{k: v for k, v in LIBRARY_CONFIG.items() if k == "reg_covar"}, seed=seed)
    X, yaw, dist, dictionary, skipped = far_views(views, cfg, np.random.default_rng(seed))
    out, n_comp = with_object(model, name, X, yaw, dictionary, cfg, provenance)
    # which known object its views are taken for most (its look-alike from far)
    post = out.posterior(out.log_likelihood(out.project(X))).mean(axis=0)
    others = [j for j in np.argsort(-post) if j != len(out.objects) - 1]
    return out, {"views": int(len(X)), "captured": len(views), "skipped": skipped, "components": n_comp,
                 "azimuths": sorted({round(float(a)) for a in yaw}),
                 "distances_m": f"{dist.min():.2f}-{dist.max():.2f}", "dictionary_yaws": len(dictionary),
                 "own_posterior": round(float(post[-1]), 2),
                 "look_alike": f"{out.objects[others[0]]} {post[others[0]]:.2f}" if others else "none"}
