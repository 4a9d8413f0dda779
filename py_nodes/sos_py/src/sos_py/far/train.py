"""Train the far-guess models: ``./sos train far --images DIR --out MODEL`` (or ``--library``).

Training follows 002 III-B: every object pictured at T orientations and several distances, one
descriptor per image, PCA over all objects, one GMM per object. Where the papers photograph
5 distances, we synthesize them: each full-resolution image is shrunk to the sizes a far camera
sees (12-24 px by default) with a random brightness gain (0.7-1.3), blur (sigma <= 0.8 px) and
sensor noise (5/255), ``n_aug`` times (see ``features.far_view``). The full-resolution view is
kept as well. The papers' variant (``--descriptor hu_rgb82``) is trained the same way by default;
``--paper-protocol`` gives it the papers' own training instead: 5 sizes, no lighting or noise.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import re
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.special import logsumexp
from sklearn.decomposition import PCA
from sklearn.mixture import GaussianMixture

from sos_py.sim.camera_model import add_camera_argument, camera_choice

from . import features as F
from .model import FarModel, ModelError
from .pose import DICT_SIZE, normalize_crop

_NAME = re.compile(r"^(?P<obj>.+?)__(?P<deg>\d+(?:\.\d+)?)\.(png|jpg|jpeg|bmp|ppm)$", re.IGNORECASE)


@dataclass
class TrainConfig:
    descriptor: str = F.DEFAULT_DESCRIPTOR
    pca_dim: int = 24                    # 7 for the papers' variant
    standardize: bool = False            # z-score before PCA (chroma_shape is pre-scaled by block)
    n_aug: int = 12                      # far views synthesized per training image
    keep_original: bool = True
    size_px: tuple = (12, 24)            # far blob size range, px
    gain: tuple = (0.7, 1.3)
    blur_sigma_max: float = 0.8          # px
    noise_sigma: float = 5.0             # grey levels of 255
    squeeze: float = 0.0                 # width jitter fraction (mimics small turns)
    max_components: int = 6              # GMM components tried, chosen by BIC
    covariance_type: str = "full"
    reg_covar: float = 1e-3
    calibrate: bool = True               # temperature from held-out orientations
    seed: int = 0

    @classmethod
    def from_yaml(cls, **overrides) -> "TrainConfig":
        """Defaults from config/far.yaml (section ``train``), so the node's and the commands'
        values cannot drift apart; a missing file leaves the dataclass defaults."""
        vals = {}
        try:
            import yaml
            from sos_py.common.config import package_config
            path = package_config("far.yaml")
            with open(path) as f:
                vals = (yaml.safe_load(f) or {}).get("train", {}) or {}
        except (OSError, RuntimeError):
            vals = {}
        names = set(cls.__dataclass_fields__)
        vals = {k: (tuple(v) if isinstance(v, list) else v) for k, v in vals.items() if k in names}
        vals.update(overrides)
        return cls(**vals)

    @classmethod
    def paper(cls) -> "TrainConfig":
        """The papers' own recipe: 82-d Hu + RGB, PCA to 7, 5 distances, no lighting change."""
        return cls(descriptor="hu_rgb82", pca_dim=7, standardize=False, n_aug=5, keep_original=False,
                   gain=(1.0, 1.0), blur_sigma_max=0.0, noise_sigma=0.0)


@dataclass
class Sample:
    obj: str
    yaw_deg: float
    rgb: np.ndarray                      # full-resolution RGB uint8
    mask: np.ndarray | None = None       # None: from the dark background


def parse_name(name: str):
    """``objN__DEG.png`` -> ("objN", DEG) or None."""
    m = _NAME.match(name)
    return (m["obj"], float(m["deg"])) if m else None


def object_number(name: str) -> int | None:
    m = re.search(r"(\d+)$", name)
    return int(m[1]) if m else None


def parse_range(text: str | None):
    """'1-50' or '3' or '1,4,7-9' -> set of ints (None -> None)."""
    if not text:
        return None
    out = set()
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-", 1)
            out.update(range(int(a), int(b) + 1))
        elif part:
            out.add(int(part))
    return out


def list_images(folder, step: float | None = None, objects: set | None = None,
                exclude_step: float | None = None) -> list[tuple[str, float, Path]]:
    """(object, yaw, path) for ``objN__DEG.png`` files, optionally yaw multiple of ``step``."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"image folder {folder} does not exist")
    out = []
    for p in sorted(folder.iterdir()):
        parsed = parse_name(p.name)
        if not parsed:
            continue
        obj, deg = parsed
        if step and (deg % step) > 1e-6:
            continue
        if exclude_step and (deg % exclude_step) <= 1e-6:
            continue
        if objects is not None and object_number(obj) not in objects:
            continue
        out.append((obj, deg, p))
    if not out:
        raise FileNotFoundError(f"no objN__DEG images in {folder}"
                                + (f" with pose a multiple of {step}" if step else ""))
    return out


def load_samples(folder, step=None, objects=None) -> list[Sample]:
    return [Sample(o, d, F.load_rgb(p)) for o, d, p in list_images(folder, step, objects)]


def _views(sample: Sample, cfg: TrainConfig, rng):
    if cfg.keep_original:
        yield sample.rgb, sample.mask
    for _ in range(cfg.n_aug):
        if sample.mask is None:
            # a near image on a dark background: make it a far view
            yield F.far_view(sample.rgb, rng, cfg.size_px, cfg.gain, cfg.blur_sigma_max, cfg.noise_sigma,
                             cfg.squeeze), None
        else:
            # already a blob at its far size (simulator renders): lighting and noise only
            yield F.jitter(sample.rgb, rng, cfg.gain, cfg.blur_sigma_max, cfg.noise_sigma), sample.mask


def _fit_gmm(x, cfg: TrainConfig, n_components=None):
    ks = [n_components] if n_components else range(1, cfg.max_components + 1)
    best = None
    for k in ks:
        if k > len(x) // 2 and k > 1:
            break
        g = GaussianMixture(k, covariance_type=cfg.covariance_type, reg_covar=cfg.reg_covar,
                            random_state=cfg.seed, n_init=1, max_iter=200).fit(x)
        b = g.bic(x)
        if best is None or b < best[0]:
            best = (b, g)
    return best[1]


def _full_chol(g: GaussianMixture, k: int) -> np.ndarray:
    pc = g.precisions_cholesky_
    if g.covariance_type == "full":
        return pc
    if g.covariance_type == "diag":
        return np.stack([np.diag(p) for p in pc])
    if g.covariance_type == "spherical":
        return np.stack([np.eye(k) * p for p in pc])
    return np.repeat(pc[None], g.n_components, axis=0)          # tied


def fit_model(samples: list[Sample], cfg: TrainConfig, provenance: dict | None = None,
              log=print) -> FarModel:
    """Descriptors of augmented views -> standardization, PCA, per-object GMMs, temperature."""
    if not samples:
        raise ValueError("no training images")
    rng = np.random.default_rng(cfg.seed)
    objects = sorted({s.obj for s in samples}, key=lambda n: (object_number(n) or 0, n))
    oidx = {o: i for i, o in enumerate(objects)}
    X, yo, yy, skipped = [], [], [], 0
    dict_o, dict_y, dict_i, dict_m = [], [], [], []
    # dictionary for chamfer matching: per (object, yaw) the largest view (the nearest distance)
    best_view: dict = {}
    for s in samples:
        m_full = s.mask if s.mask is not None else F.mask_from_dark_background(s.rgb)
        key = (s.obj, float(s.yaw_deg))
        if int(np.count_nonzero(m_full)) > best_view.get(key, (0, None, None))[0]:
            best_view[key] = (int(np.count_nonzero(m_full)), s.rgb, m_full)
    for (obj, yaw), (_, rgb, m_full) in sorted(best_view.items(), key=lambda kv: (oidx[kv[0][0]], kv[0][1])):
        try:
            gi, mi = normalize_crop(rgb, m_full, DICT_SIZE)
        except F.FeatureError:
            continue
        dict_o.append(oidx[obj])
        dict_y.append(yaw)
        dict_i.append(gi)
        dict_m.append(mi)
    from sos_py.common.executor import progress

    for s in progress(samples, desc="far train: descriptors", unit="image"):
        for img, mask in _views(s, cfg, rng):
            m = mask if mask is not None else F.mask_from_dark_background(img)
            try:
                X.append(F.describe(img, m, cfg.descriptor))
            except F.FeatureError:
                skipped += 1
                continue
            yo.append(oidx[s.obj])
            yy.append(s.yaw_deg)
    X, yo, yy = np.array(X), np.array(yo, np.int32), np.array(yy, np.float32)
    missing = [o for i, o in enumerate(objects) if not np.any(yo == i)]
    if missing:
        raise ValueError(f"no usable view of object(s) {', '.join(missing)} (masks too small?)")
    log(f"far train: {len(samples)} images, {len(objects)} objects, {len(X)} views "
        f"({skipped} skipped), descriptor {cfg.descriptor} ({X.shape[1]}-d)")

    mean = X.mean(axis=0)
    scale = X.std(axis=0) + 1e-6 if cfg.standardize else np.ones(X.shape[1])
    k = min(cfg.pca_dim, X.shape[1], len(X) - 1)
    pca = PCA(k, random_state=cfg.seed).fit((X - mean) / scale)
    Z = pca.transform((X - mean) / scale)

    gmms = [_fit_gmm(Z[yo == i], cfg) for i in progress(range(len(objects)), desc="far train: GMMs",
                                                          unit="object")]
    temperature = _calibrate(Z, yo, yy, gmms, cfg) if cfg.calibrate else 1.0
    comp_object = np.concatenate([np.full(g.n_components, i, np.int32) for i, g in enumerate(gmms)])
    model = FarModel(
        descriptor=cfg.descriptor, objects=objects, feat_mean=mean, feat_scale=scale,
        pca_components=pca.components_,
        comp_object=comp_object,
        comp_logw=np.concatenate([np.log(g.weights_) for g in gmms]),
        comp_mean=np.concatenate([g.means_ for g in gmms]),
        comp_prec_chol=np.concatenate([_full_chol(g, k) for g in gmms]),
        temperature=float(temperature),
        train_vectors=Z.astype(np.float32), train_object=yo, train_yaw=yy,
        dict_object=np.array(dict_o, np.int32), dict_yaw=np.array(dict_y, np.float32),
        dict_images=np.array(dict_i, np.uint8).reshape(-1, DICT_SIZE, DICT_SIZE),
        dict_masks=np.array(dict_m, np.uint8).reshape(-1, DICT_SIZE, DICT_SIZE),
        provenance={"created_utc": _dt.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
                    "config": {k_: (list(v) if isinstance(v, tuple) else v) for k_, v in asdict(cfg).items()},
                    "n_images": len(samples), "n_views": int(len(X)),
                    "pca_explained_variance": float(pca.explained_variance_ratio_.sum()),
                    "components_per_object": [int(g.n_components) for g in gmms],
                    **(provenance or {})})
    log(f"far train: PCA {X.shape[1]}->{k} keeps {pca.explained_variance_ratio_.sum():.3f} of the "
        f"variance; GMM components per object {min(model.provenance['components_per_object'])}-"
        f"{max(model.provenance['components_per_object'])}; temperature {temperature:.2f}")
    return model


def _calibrate(Z, yo, yy, gmms, cfg: TrainConfig) -> float:
    """Temperature minimizing the log-loss on orientations held out of the GMMs.

    Test views fall between training orientations, so likelihoods measured on the training
    views themselves are far too confident; refitting on every other orientation and scoring
    the rest gives likelihood ratios of the size a new view produces.
    """
    n_obj = len(gmms)
    ll_rows, truth = [], []
    for fold in (0, 1):
        fit_sel = np.zeros(len(Z), bool)
        for i in range(n_obj):
            uy = np.unique(yy[yo == i])
            if len(uy) < 2:
                return 1.0
            keep = set(uy[fold::2].tolist())
            fit_sel |= (yo == i) & np.isin(yy, list(keep))
        held = ~fit_sel
        ll = np.empty((held.sum(), n_obj))
        for i in range(n_obj):
            x = Z[fit_sel & (yo == i)]
            g = _fit_gmm(x, cfg, n_components=min(gmms[i].n_components, max(1, len(x) // 2)))
            ll[:, i] = g.score_samples(Z[held])
        ll_rows.append(ll)
        truth.append(yo[held])
    ll, truth = np.vstack(ll_rows), np.concatenate(truth)
    best_t, best_loss = 1.0, np.inf
    for t in np.geomspace(1.0, 1e4, 81):
        a = ll / t
        loss = -(a[np.arange(len(a)), truth] - logsumexp(a, axis=1)).mean()
        if loss < best_loss:
            best_t, best_loss = float(t), loss
    return best_t


# ---------------------------------------------------------------------------------------------
# command line

def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sos train far", description=__doc__.split("\n\n")[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--images", help="folder of objN__DEG.png images on a dark background")
    src.add_argument("--library", action="store_true", help="render the simulator's object library")
    p.add_argument("--out", required=True, help="model file to write (.npz)")
    p.add_argument("--step", type=float, default=None, help="use only poses that are multiples of STEP deg")
    p.add_argument("--objects", default=None, help="object numbers, e.g. 1-50")
    p.add_argument("--descriptor", default=F.DEFAULT_DESCRIPTOR, choices=sorted(F.DESCRIPTORS))
    p.add_argument("--paper-protocol", action="store_true",
                   help="the papers' recipe (hu_rgb82, PCA 7, 5 sizes, no lighting augmentation)")
    p.add_argument("--pca-dim", type=int, default=None)
    p.add_argument("--n-aug", type=int, default=None, help="far views synthesized per image")
    p.add_argument("--orientations", type=int, default=18, help="--library: T orientations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jobs", type=int, default=1, help="--library: objects rendered in parallel local processes")
    add_camera_argument(p)   # --library: the simulated Kinect of the renders
    return p


def config_from_args(args) -> TrainConfig:
    if args.paper_protocol:
        cfg = TrainConfig.paper()
    elif args.descriptor == "hu_rgb82":
        cfg = TrainConfig.from_yaml(descriptor="hu_rgb82", pca_dim=7)
    else:
        cfg = TrainConfig.from_yaml(descriptor=args.descriptor)
    if args.pca_dim:
        cfg.pca_dim = args.pca_dim
    if args.n_aug is not None:
        cfg.n_aug = args.n_aug
    cfg.seed = args.seed
    return cfg


def library_samples(orientations: int, log=print, jobs: int = 1, realistic: bool | None = None
                    ) -> tuple[list[Sample], dict]:
    """The simulator's object library at T orientations and 5 distances (5-8 m), cached;
    rendered one object per task on ``jobs`` local workers; ``realistic``: the simulated Kinect
    (None: kinect.yaml's realism)."""
    from sos_py.common.config import workspace_root
    from . import library
    az = [360.0 * t / orientations for t in range(orientations)]
    return library.render_views(library.object_names(), az, library.DISTANCES_M,
                                cache=workspace_root() / "out" / "far", log=log, jobs=jobs,
                                realistic=realistic)


# renders are far views already: jitter only; fewer views per object than COIL, so more
# covariance regularization (measured on the library: top1 0.914 -> 0.926)
LIBRARY_CONFIG = dict(n_aug=3, keep_original=True, reg_covar=1e-2)


def main(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    cfg = config_from_args(args)
    try:
        if args.library:
            samples, prov = library_samples(args.orientations, jobs=args.jobs,
                                            realistic=camera_choice(args.camera))
            for k_, v_ in LIBRARY_CONFIG.items():
                setattr(cfg, k_, v_ if args.n_aug is None or k_ != "n_aug" else args.n_aug)
        else:
            samples = load_samples(args.images, args.step, parse_range(args.objects))
            prov = {"source": str(Path(args.images).resolve()), "step_deg": args.step,
                    "objects": args.objects}
        prov["command"] = "./sos train far " + " ".join(argv)
        model = fit_model(samples, cfg, prov)
        model.save(args.out)
    except (FileNotFoundError, ValueError, RuntimeError, ModelError, F.FeatureError) as e:
        print(f"sos train far: {e}", file=sys.stderr)
        return 1
    print(f"far train: wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
