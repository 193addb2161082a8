"""Agreement of the labeller's rule schemes with the synthetic corpus's true patterns.

The graf4 and fine6 rules (sklearn_headmotion.labelling) were tuned on the corpus of
``random_state=0``; this script scores them on other seeds (default 1), which they have
not seen. For each scheme it prints the frame agreement and Cohen's kappa of the labels
at 100 frames/s against the true per-frame patterns, and the confusion matrix.

Targets: graf4 agreement at least 70%, fine6 at least 60%.

Run: python benchmarks/bench_labeller.py [--seed 1] [--utterances 163] [--quick]
"""

import numpy as np
from _bench import benchmark_parser, quick_note, verdict
from sklearn.metrics import cohen_kappa_score, confusion_matrix

from sklearn_headmotion import HeadMotionLabeller, Resampler, make_talking_head_corpus

TARGETS = {"graf4": 0.70, "fine6": 0.60}


def evaluate(corpus, scheme):
    head = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    true = Resampler(source_rate=corpus.frame_rate, target_rate=100, kind="nearest").fit_transform(
        corpus.patterns[scheme].labels
    )
    labeller = HeadMotionLabeller(scheme=scheme, frame_rate=100).fit(head)
    pred = labeller.transform(head)
    t, p = np.concatenate(true), np.concatenate(pred)
    return (t == p).mean(), cohen_kappa_score(t, p), confusion_matrix(t, p), labeller.classes_


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--utterances", type=int, default=163)
    args = parser.parse_args()
    quick_note(args.quick)
    if args.quick:
        args.utterances = 12
    corpus = make_talking_head_corpus(n_utterances=args.utterances, random_state=args.seed)
    print(f"corpus: {args.utterances} utterances, random_state={args.seed}")
    for scheme in ("graf4", "fine6"):
        agreement, kappa, confusion, classes = evaluate(corpus, scheme)
        met = verdict(agreement >= TARGETS[scheme])
        print(
            f"\n{scheme}: frame agreement {agreement:.1%}, Cohen's kappa {kappa:.3f} "
            f"(target >= {TARGETS[scheme]:.0%}: {met})"
        )
        print("confusion (rows true, columns labeled): " + " ".join(f"{c:>6s}" for c in classes))
        for name, row in zip(classes, confusion):
            print(f"{name:>41s} " + " ".join(f"{v:6d}" for v in row))


if __name__ == "__main__":
    main()
