"""Print the tests CI runs on the oldest supported dependencies, one path a line.

The first pass of the tests runs on what pip resolves today; the oldest pass
(``.ci/oldest-constraints.txt``) repeats what depends on the libraries' versions. It is
chosen by layer, as the package is built:

- run there (:data:`ON_OLDEST`): every module's doctests, and the tests of the layers
  that call the dependencies themselves: features (librosa, soundfile, soxr, numba),
  models (hmmlearn, SciPy's LAPACK and signal code, scikit-learn's estimator API),
  metrics (SciPy), datasets (the file readers), model files (skops, joblib's pickles),
  the parallel code (joblib, threadpoolctl), scikit-learn's estimator and parameter
  checks, and the start-up and Ctrl-C tests (NumPy's import: an interrupt inside it
  behaved differently on NumPy 1.24);
- left out (:data:`COMPOSED`): what only composes those layers, whose failure on older
  libraries would come from a layer tested there (the comparison end to end, the
  commands' runs, the reports and figures, the release and documentation checks), and
  the tests of the extras, which that environment does not install. Streaming is a
  composition too: it runs the fitted models and MLPG in chunks, and its tests compare
  the chunks with the offline prediction.

Every test module is in exactly one of the two lists (``tests/test_release.py`` checks
it), so that a new one is placed on purpose.

Run: ``python3 .ci/oldest_tests.py``
"""

#: Test modules (or folders) run on the oldest dependencies, and the package's doctests.
ON_OLDEST = (
    "sklearn_headmotion",
    "tests/features",
    "tests/models",
    "tests/metrics",
    "tests/systems",
    "tests/datasets/test_corpora.py",
    "tests/datasets/test_io.py",
    "tests/datasets/test_synthetic.py",
    "tests/datasets/test_avatar_files.py",
    "tests/comparison/test_folds.py",
    "tests/comparison/test_cross_validation.py",
    "tests/test_buffers.py",
    "tests/test_common.py",
    "tests/test_hostile_files.py",
    "tests/test_hostile_input.py",
    "tests/test_interrupt.py",
    "tests/test_labelling.py",
    "tests/test_package.py",
    "tests/test_parallel.py",
    "tests/test_public_functions.py",
    "tests/test_sequences.py",
)

#: Test modules left out of the oldest pass: compositions of the layers above, extras.
COMPOSED = (
    "tests/comparison/test_compare_parallel.py",
    "tests/comparison/test_truth_free_scoring.py",
    "tests/datasets/test_video.py",
    "tests/streaming/test_stream.py",
    "tests/streaming/test_stream_command.py",
    "tests/streaming/test_vmc.py",
    "tests/test_cli.py",
    "tests/test_cli_frictions.py",
    "tests/test_cli_subprocess.py",
    "tests/test_dask.py",
    "tests/test_docs.py",
    "tests/test_docstrings.py",
    "tests/test_extras.py",
    "tests/test_integration.py",
    "tests/test_output_folders.py",
    "tests/test_permissions.py",
    "tests/test_progress.py",
    "tests/test_rating.py",
    "tests/test_release.py",
    "tests/test_visualization.py",
)

if __name__ == "__main__":
    print("\n".join(ON_OLDEST))
