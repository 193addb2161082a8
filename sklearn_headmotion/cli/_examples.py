"""The examples at the end of every sub-command's ``--help``."""

#: A few lines that show each sub-command at work, at the end of its ``--help``.
EXAMPLES = {
    "compare": [
        "headmotion compare --n-jobs 2 -o results/",
        "headmotion compare --quick",
        "headmotion compare --corpus my_data/ --folds speakers --n-jobs 2 -o results/",
    ],
    "score": [
        "headmotion score --truth my_data/ --predictions mine=my_outputs/ -o scores/",
        "headmotion score --predictions sadtalker=videos_a/ --predictions hallo=videos_b/ "
        "--builtin -o scores/",
        "headmotion score --predictions grid=videos/ --crop 0:0:512:512 -o scores/",
    ],
    "train": [
        "headmotion train --corpus my_data/ --model natural -o natural.skops",
        "headmotion train --corpus my_clips/ --model mlp-context --center utterance -o net.skops",
    ],
    "adapt": [
        "headmotion adapt natural --corpus my_clips/ --center utterance -o me.skops",
    ],
    "predict": [
        "headmotion predict natural speech.wav -o out/",
        "headmotion predict model.skops a.wav b.m4a -o out/ --format bvh --frame-rate 30",
        "headmotion predict natural speech.wav -o take.glb",
        "headmotion predict natural speech.wav -o take.pkl --template my_driving.pkl",
        "headmotion predict natural speech.wav -o pose.npy --format anitalker",
    ],
    "convert": [
        "headmotion convert take.csv -o take.pkl --template my_driving.pkl",
        "headmotion convert template.pkl -o pose.mat --format dreamtalk",
        "headmotion convert talk.mp4 -o pose.npy --format aniportrait",
    ],
    "stream": [
        "headmotion stream natural speech.wav --realtime",
        "arecord -f S16_LE -r 16000 -c 1 -t raw | headmotion stream natural - --sr 16000",
    ],
    "extract": [
        "headmotion extract talk1.mp4 talk2.mp4 -o my_data/ --split-at-pauses",
    ],
    "render": [
        "headmotion render --model natural --audio speech.wav -o speech.mp4",
        "headmotion render --audio speech.wav --motion speech.csv -o speech.gif",
    ],
    "rating-kit": [
        "headmotion rating-kit s1.wav s2.wav --system natural=natural "
        "--system recorded=my_data/ --pairs --anchor still -o kit/",
    ],
    "rating-results": [
        "headmotion rating-results kit/key.csv answers_*.csv --exclude-failing",
    ],
}
