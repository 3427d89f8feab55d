"""morph against R's ``shapes`` package (Dryden) on the datasets it ships (issue 24).

R writes each dataset as a TPS file (and its raw numbers), its pairwise Riemannian distances
(``riemdist``), the full Procrustes mean and each specimen's distance to it
(``procGPA(x, scale = TRUE)``, converged tightly) and the principal component standard
deviations at R's ``tangentcoords = "expomap"`` setting. morph reads the TPS files back and
computes the same. Skipped, with the reason, where ``Rscript`` or ``shapes`` is absent
(``.ci/run`` installs Debian's ``r-base-core`` and ``r-cran-shapes``).
"""

import shutil
import subprocess

import numpy as np
import pytest

from morph import distance_matrix, procrustes, shape_distance, tangent_pca
from morph.analysis.mean import FrechetMean
from morph.io import load_landmarks
from morph.manifolds import KendallShapes

# One worker runs every test here, so that R exports the datasets once per run.
pytestmark = pytest.mark.xdist_group("r")

DATASETS = ("gorf.dat", "gorm.dat", "panf.dat", "panm.dat", "pongof.dat", "pongom.dat",
            "digit3.dat", "qcet2.dat", "qlet2.dat", "qset2.dat", "schizophrenia.dat",
            "macf.dat", "macm.dat", "dna.dat", "protein", "gels", "nsa", "sooty",
            "apes$x", "brains$x", "macaques$x", "mice$x", "rats$x", "sand$x",
            "schizophrenia$x", "steroids$x", "cortical$x", "sooty.dat")
#: Datasets R only writes out and measures distances on (its procGPA of cortical's 500
#: landmarks alone takes 30 s; sooty.dat has two specimens): read back and compared, not
#: Procrustes-analysed.
READ_ONLY = ("cortical$x", "sooty.dat")  # sooty.dat: two specimens, nothing to analyse
ANALYSED = tuple(d for d in DATASETS if d not in READ_ONLY)


def _name(dataset: str) -> str:
    """The files' base name of a dataset: ``gorf.dat`` -> ``gorf_dat``, ``apes$x`` -> ``apes_x``
    (sooty and sooty.dat are two datasets)."""
    return dataset.replace(".", "_").replace("$", "_")


# Not here: shells (no configurations), humanmove (a 4-D array of movements).

R_SCRIPT = r"""
suppressMessages(library(shapes))
out <- commandArgs(trailingOnly = TRUE)[1]
sets <- strsplit(commandArgs(trailingOnly = TRUE)[2], ",")[[1]]
f17 <- function(v) formatC(v, digits = 17, format = "g")
for (nm in sets) {
  parts <- strsplit(nm, "$", fixed = TRUE)[[1]]
  data(list = parts[1])
  x <- get(parts[1])
  if (length(parts) == 2) x <- x[[parts[2]]]
  x <- array(as.numeric(x), dim(x))
  k <- dim(x)[1]; m <- dim(x)[2]; n <- dim(x)[3]
  id <- gsub("[.$]", "_", nm)
  base <- file.path(out, id)
  con <- file(paste0(base, ".tps"), "w")
  for (i in 1:n) {
    writeLines(paste0(if (m == 3) "LM3=" else "LM=", k), con)
    for (j in 1:k) writeLines(paste(f17(x[j, , i]), collapse = " "), con)
    writeLines(paste0("ID=", id, "_", i), con)
  }
  close(con)
  raw <- t(apply(x, 3, function(a) as.vector(t(a))))
  write.table(f17(raw), paste0(base, "-raw.txt"), row.names = FALSE, col.names = FALSE,
              quote = FALSE)
  csv <- data.frame(id = paste0(id, "_", 1:n), f17(raw))
  names(csv) <- c("id", paste0(c("x", "y", "z")[1:m], rep(1:k, each = m)))
  write.csv(csv, paste0(base, ".csv"), row.names = FALSE, quote = FALSE)
  nd <- min(n, 40)  # R's riemdist is one call a pair: the first 40 specimens
  d <- matrix(0, nd, nd)
  for (i in 1:(nd - 1)) for (j in (i + 1):nd) {
    d[i, j] <- riemdist(x[, , i], x[, , j])
    d[j, i] <- d[i, j]
  }
  write.table(f17(d), paste0(base, "-riemdist.txt"), row.names = FALSE, col.names = FALSE,
              quote = FALSE)
  if (nm %in% strsplit(commandArgs(trailingOnly = TRUE)[3], ",")[[1]]) next
  g <- procGPA(x, scale = TRUE, tol1 = 1e-13, tol2 = 1e-13, proc.output = FALSE)
  write.table(f17(g$mshape), paste0(base, "-mshape.txt"), row.names = FALSE,
              col.names = FALSE, quote = FALSE)
  writeLines(f17(g$rho), paste0(base, "-rho.txt"))
  xs <- x
  for (i in 1:n) xs[, , i] <- x[, , i] / centroid.size(x[, , i])
  pp <- procGPA(xs, scale = FALSE, tol1 = 1e-13, tol2 = 1e-13, proc.output = FALSE,
                pcaoutput = FALSE)
  write.table(f17(pp$mshape), paste0(base, "-partial-mshape.txt"), row.names = FALSE,
              col.names = FALSE, quote = FALSE)
  e <- procGPA(x, tangentcoords = "expomap", tol1 = 1e-13, tol2 = 1e-13, proc.output = FALSE)
  writeLines(f17(e$pcasd), paste0(base, "-pcasd.txt"))
  write.table(f17(e$mshape), paste0(base, "-expomap-mshape.txt"), row.names = FALSE,
              col.names = FALSE, quote = FALSE)
}
"""


@pytest.fixture(scope="module")
def r_results(tmp_path_factory):
    if shutil.which("Rscript") is None:
        pytest.skip("Rscript is not installed (apt-get install r-base-core r-cran-shapes)")
    probe = subprocess.run(["Rscript", "-e", "library(shapes)"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip("R's shapes package is not installed (apt-get install r-cran-shapes)")
    out = tmp_path_factory.mktemp("r")
    script = out / "export.R"
    script.write_text(R_SCRIPT)
    run = subprocess.run(["Rscript", str(script), str(out), ",".join(DATASETS),
                          ",".join(READ_ONLY)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    return out


def _read(out, name, what):
    return np.loadtxt(out / f"{name}-{what}.txt", ndmin=1)


@pytest.mark.parametrize("dataset", DATASETS)
def test_tps_and_csv_files_written_by_r_read_back_exactly(r_results, dataset):
    """Every dataset, as TPS and as CSV (one specimen a row, with R's header), reads without
    options and gives R's numbers bit for bit."""
    name = _name(dataset)
    raw = _read(r_results, name, "raw")
    for suffix in (".tps", ".csv"):
        lm = load_landmarks(r_results / f"{name}{suffix}", dim=None)
        assert lm.coords.shape[0] == raw.shape[0]
        np.testing.assert_array_equal(lm.coords.reshape(len(raw), -1), raw)
        assert lm.ids[0] == f"{name}_1"


@pytest.mark.parametrize("dataset", DATASETS)
def test_riemannian_distances_match_riemdist(r_results, dataset):
    name = _name(dataset)
    coords = load_landmarks(r_results / f"{name}.tps").coords
    theirs = _read(r_results, name, "riemdist")
    ours = distance_matrix(coords[: len(theirs)])
    # R's riemdist takes an arccos: near 0 it has only ~sqrt(eps) = 1.5e-8 absolute accuracy
    # (morph's atan2 form is accurate there; sooty has specimens 2e-8 rad apart).
    tol = np.where(theirs < 1e-4, 3e-8, 1e-10)
    assert np.all(np.abs(ours - theirs) <= tol)


@pytest.mark.parametrize("dataset", ANALYSED)
def test_full_procrustes_mean_matches_procgpa(r_results, dataset):
    """morph's full GPA consensus is R's mshape (same shape: distance 0 to R's convergence),
    and each specimen's distance to R's mean is R's rho."""
    name = _name(dataset)
    coords = load_landmarks(r_results / f"{name}.tps").coords
    mshape = _read(r_results, name, "mshape").reshape(coords.shape[1:])
    ours = procrustes(coords, scaling="full")
    assert ours.converged
    assert shape_distance(ours.consensus, mshape) < 1e-7  # R's convergence at tol 1e-13
    rho = np.array([shape_distance(c, mshape) for c in coords])
    np.testing.assert_allclose(rho, _read(r_results, name, "rho"), rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours.distances, rho, rtol=0, atol=1e-7)


@pytest.mark.parametrize("dataset", ANALYSED)
def test_partial_procrustes_mean_matches_procgpa_of_unit_sizes(r_results, dataset):
    """morph's partial GPA (the default) is R's procGPA(x / centroid size, scale = FALSE)."""
    name = _name(dataset)
    coords = load_landmarks(r_results / f"{name}.tps").coords
    mshape = _read(r_results, name, "partial-mshape").reshape(coords.shape[1:])
    ours = procrustes(coords)
    assert ours.converged and shape_distance(ours.consensus, mshape) < 1e-7


@pytest.mark.parametrize("dataset", ANALYSED)
def test_tangent_coordinates_match_procgpa_expomap(r_results, dataset):
    """R's ``tangentcoords = "expomap"``: morph's Log maps at R's mean, centred, with R's
    divisor n - 1, have R's principal component standard deviations; and morph's tangent PCA
    at that mean (uncentred, divisor n: its own convention at the Fréchet mean, where the Logs
    average to zero) differs from them by the centring only."""
    name = _name(dataset)
    coords = load_landmarks(r_results / f"{name}.tps").coords
    n, k, m = coords.shape
    space = KendallShapes(k, m)
    mean = space.project(_read(r_results, name, "expomap-mshape").reshape(k, m))
    logs = space.log(mean, space.project(coords)).reshape(n, -1)
    centred = logs - logs.mean(axis=0)
    r_sd = _read(r_results, name, "pcasd")
    ours = np.linalg.svd(centred, compute_uv=False) / np.sqrt(n - 1)
    count = min(len(r_sd), n - 1, 8)
    np.testing.assert_allclose(ours[:count], r_sd[:count], rtol=1e-7, atol=1e-8 * r_sd[0])
    pca = tangent_pca(coords, mean=FrechetMean(mean, 0, True, 0.0, 0.0))
    uncentred = np.linalg.svd(logs, compute_uv=False) ** 2 / n
    count = min(count, len(pca.explained_variance))
    np.testing.assert_allclose(pca.explained_variance[:count], uncentred[:count], rtol=1e-9)


GROUP_TEST_SCRIPT = r"""
suppressMessages(library(shapes)); suppressMessages(library(abind))
args <- commandArgs(trailingOnly = TRUE)
data(list = args[1]); data(list = args[2]); A <- get(args[1]); B <- get(args[2])
n1 <- dim(A)[3]; n2 <- dim(B)[3]
f17 <- function(v) formatC(v, digits = 17, format = "g")
set.seed(1)
t <- testmeanshapes(A, B, resamples = 200)
pool <- procGPA(abind(A, B), scale = TRUE, tangentcoords = "partial", pcaoutput = FALSE,
                tol1 = 1e-13, tol2 = 1e-13)
for (i in 1:(n1 + n2)) pool$tan[, i] <- pool$tan[, i] / Enorm(pool$tan[, i]) * pool$rho[i]
h <- shapes:::Hotelling(pool, n1, n2); g <- shapes:::Goodall(pool, n1, n2)
j <- shapes:::James(pool, n1, n2, table = TRUE)
cat(f17(c(t$H, t$H.pvalue, t$H.table.pvalue, t$G, t$G.pvalue, t$G.table.pvalue, t$J,
          t$J.pvalue, t$J.table.pvalue, h$F, h$pval, g$F, g$pval, j$Tsq, j$pval)), "\n")
"""


@pytest.mark.parametrize("pair", [("gorf.dat", "gorm.dat"), ("macf.dat", "macm.dat")])
def test_mean_shape_test_matches_testmeanshapes(r_results, tmp_path, pair):
    """Hotelling's, Goodall's and James' statistics and table p-values equal R's on a tightly
    converged pool (to 1e-9), and testmeanshapes' own (whose pool stops at GPA tolerance 1e-5)
    to 1e-5; permutation p-values agree within their sampling error."""
    from morph.analysis import mean_shape_test, procrustes_anova

    script = tmp_path / "test.R"
    script.write_text(GROUP_TEST_SCRIPT)
    run = subprocess.run(["Rscript", str(script), *pair], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    r = np.array(run.stdout.split()[-15:], dtype=float)
    a, b = (load_landmarks(r_results / f"{_name(p)}.tps").coords for p in pair)
    t = mean_shape_test(a, b, permutations=200, seed=1)
    np.testing.assert_allclose([t.H, t.G, t.J], r[[9, 11, 13]], rtol=1e-9)
    np.testing.assert_allclose([t.H_table_pvalue, t.G_table_pvalue], r[[10, 12]],
                               rtol=1e-6, atol=1e-15)
    assert t.J_table_pvalue == pytest.approx(r[14], abs=1e-3)  # R's 1000-point grid
    np.testing.assert_allclose([t.H, t.G, t.J], r[[0, 3, 6]], rtol=1e-5)
    for ours, theirs in ((t.H_pvalue, r[1]), (t.G_pvalue, r[4]), (t.J_pvalue, r[7])):
        assert abs(ours - theirs) < 4 * np.sqrt(max(theirs, 1 / 201) / 200) + 1 / 201
    # The one-factor Procrustes ANOVA of two groups has Goodall's F as its F.
    anova = procrustes_anova(np.concatenate([a, b]), ["a"] * len(a) + ["b"] * len(b),
                             permutations=99)
    assert anova.f == pytest.approx(t.G, rel=1e-10)
    assert anova.df == (1, len(a) + len(b) - 2)
    assert 0 < anova.r_squared < 1 and 0 < anova.p_value <= 1
