"""What ``headmotion stream`` does: speech in as it comes, poses out as they are final.

Speech comes from a file (at real-time pace with ``--realtime``, else as fast as it
goes), from raw PCM on standard input, or from a microphone (the ``microphone`` extra).
Poses go to standard output as JSON lines or CSV, and to a VMC receiver with ``--vmc``.
Progress and warnings go to standard error.
"""

import json
import sys
import time

import numpy as np

from ..features._audio_formats import AUDIO_FORMATS
from ..streaming._sources import (
    RAW_FORMATS,
    file_chunks,
    microphone_chunks,
    raw_chunks,
    resampled_chunks,
)
from . import _options as options
from ._common import CommandError, check_model_first, load_system

#: Seconds between two progress lines, and between two warnings of late poses.
_REPORT_EVERY = 2.0


def add_command(commands):
    stream_parser = commands.add_parser(
        "stream",
        help="stream head motion from speech as it is spoken (live avatars)",
        description=(
            "Predict head motion while speech comes in: from a file (at real-time pace "
            "with --realtime), from raw PCM on standard input ('-', e.g. arecord -f "
            "S16_LE -r 16000 -c 1 -t raw | headmotion stream model.skops -), or from the "
            "microphone (the 'microphone' extra). Poses go to standard output as JSON "
            "lines or CSV as soon as they are final, a fixed latency (the look-ahead plus "
            "one frame) after their time, and to avatar software over VMC with --vmc. "
            "Systems that stream: natural, energy-timed, mlp-paper, mlp-context and the "
            "random baselines."
        ),
    )
    stream_parser.add_argument("model", help=options.MODEL_HELP)
    stream_parser.add_argument(
        "audio",
        nargs="?",
        help="speech file (" + AUDIO_FORMATS + "), or '-' for raw mono PCM on standard "
        "input (with --sr)",
    )
    stream_parser.add_argument(
        "--sr",
        type=int,
        default=None,
        metavar="HZ",
        help="sample rate of raw PCM on standard input (required with '-': raw PCM has "
        "no header to say it); resampled to the model's",
    )
    stream_parser.add_argument(
        "--microphone", action="store_true", help="listen to the default microphone"
    )
    stream_parser.add_argument(
        "--realtime", action="store_true", help="read a file at the pace it would be spoken"
    )
    stream_parser.add_argument(
        "--raw-format",
        choices=sorted(RAW_FORMATS),
        default="s16le",
        help="sample format of raw PCM on standard input (default: %(default)s)",
    )
    stream_parser.add_argument(
        "--lookahead",
        type=float,
        default=0.3,
        metavar="S",
        help="seconds of speech heard past a pose before it is sent (default: %(default)s)",
    )
    stream_parser.add_argument(
        "--chunk-ms",
        type=int,
        default=20,
        metavar="MS",
        help="milliseconds of audio per step (default: %(default)s)",
    )
    stream_parser.add_argument(
        "--output-format",
        choices=("jsonl", "csv", "none"),
        default="jsonl",
        help="poses on standard output (default: %(default)s)",
    )
    stream_parser.add_argument(
        "--vmc",
        nargs="?",
        const="127.0.0.1:39539",
        metavar="HOST:PORT",
        help="also send the head bone's rotation over the VMC protocol (OSC over UDP; "
        "the 'avatar' extra) to HOST:PORT (default when given alone: 127.0.0.1:39539)",
    )
    options.add_seed_option(stream_parser)
    options.add_trust_pickle_option(stream_parser)
    options.add_quiet_option(stream_parser)
    stream_parser.set_defaults(func=stream)


class PoseWriter:
    """Poses to standard output as JSON lines or CSV, and to a VMC receiver."""

    def __init__(self, output_format, frame_rate, vmc=None, out=None):
        self.format, self.frame_rate, self.vmc = output_format, frame_rate, vmc
        self.out = sys.stdout if out is None else out
        if self.format == "csv":
            self.out.write("time_s,pitch_deg,yaw_deg,roll_deg\n")

    def write(self, poses, first_frame):
        times = (first_frame + np.arange(len(poses))) / self.frame_rate
        if self.format == "jsonl":
            for t, (pitch, yaw, roll) in zip(times, poses):
                record = {"time": round(float(t), 6), "pitch": float(pitch)}
                record.update(yaw=float(yaw), roll=float(roll))
                self.out.write(json.dumps(record) + "\n")
        elif self.format == "csv":
            for t, (pitch, yaw, roll) in zip(times, poses):
                self.out.write(f"{t:.6f},{pitch:.6f},{yaw:.6f},{roll:.6f}\n")
        if self.format != "none":
            self.out.flush()
        if self.vmc is not None and len(poses):
            self.vmc.send(poses, first_time=times[0], frame_rate=self.frame_rate)


class Pacer:
    """Real-time pace and the bookkeeping of late poses and progress lines."""

    def __init__(self, stream, *, realtime, live, quiet):
        self.stream, self.realtime, self.live, self.quiet = stream, realtime, live, quiet
        self.start = time.monotonic()
        self.heard = 0  # samples
        self.compute = 0.0
        self.late = self.dropped = 0
        self._last_report = self._last_warning = self.start

    def wait_for(self, n_samples):
        """With ``--realtime``, sleep until the audio up to here would have been spoken."""
        if self.realtime:
            due = self.start + (self.heard + n_samples) / self.stream.sr
            time.sleep(max(0.0, due - time.monotonic()))

    def count(self, n_samples, n_poses, seconds, dropped):
        self.heard += n_samples
        self.compute += seconds
        self.dropped += dropped
        now = time.monotonic()
        if self.realtime or self.live:
            # A pose is due one latency after its time; one frame later it is late.
            newest = (self.stream.n_emitted - 1) / self.stream.frame_rate
            due = self.start + newest + self.stream.latency + 1.0 / self.stream.frame_rate
            if n_poses and now > due:
                self.late += n_poses
        if self.quiet:
            return
        if (self.late or self.dropped) and now - self._last_warning >= _REPORT_EVERY:
            print(
                f"warning: {self.late} poses came out more than one frame late and "
                f"{self.dropped} audio blocks were dropped so far (a busy machine?)",
                file=sys.stderr,
            )
            self._last_warning = now
        if now - self._last_report >= _REPORT_EVERY:
            self.report()
            self._last_report = now

    def report(self):
        speech = self.heard / self.stream.sr
        share = 100.0 * self.compute / speech if speech else 0.0
        trouble = ""
        if self.realtime or self.live:
            trouble = f"; {self.late} poses late, {self.dropped} audio blocks dropped"
        print(
            f"streamed {speech:.1f} s of speech; computing took {share:.1f}% of real time; "
            f"latency {1000 * self.stream.latency:.0f} ms{trouble}",
            file=sys.stderr,
        )


def stream(args):
    from ..streaming import HeadMotionStream, VMCSender
    from ..streaming._vmc import parse_address

    sources = [args.audio is not None, args.microphone]
    if sum(sources) != 1:
        raise CommandError(
            "give one source: an audio file, '-' for raw PCM on stdin, or --microphone"
        )
    if args.chunk_ms < 1:
        raise CommandError(f"--chunk-ms must be at least 1, got {args.chunk_ms}")
    if args.audio not in (None, "-"):
        check_model_first("stream", args.model, [args.audio])
    system = load_system(args.model, args.trust_pickle)
    seed = options.DEFAULT_SEED if args.seed is None else args.seed
    speech_stream = HeadMotionStream(system, lookahead=args.lookahead, random_state=seed)
    vmc = VMCSender(*parse_address(args.vmc)) if args.vmc else None
    chunk = max(1, int(round(args.chunk_ms * system.sr / 1000)))
    if args.microphone:
        chunks = microphone_chunks(system.sr, chunk)
    elif args.audio == "-":
        if args.sr is None or args.sr < 1:
            raise CommandError(
                "raw PCM on standard input carries no sample rate: give it with --sr "
                f"(e.g. --sr {system.sr}, the model's rate)"
            )
        raw = raw_chunks(
            sys.stdin.buffer,
            RAW_FORMATS[args.raw_format],
            max(1, int(round(args.chunk_ms * args.sr / 1000))),
        )
        chunks = resampled_chunks(raw, args.sr, system.sr)
    else:
        chunks = file_chunks(args.audio, system.sr, chunk)
    writer = PoseWriter(args.output_format, system.frame_rate, vmc)
    pacer = Pacer(speech_stream, realtime=args.realtime, live=args.microphone, quiet=args.quiet)
    if not args.quiet:
        print(
            f"streaming with {speech_stream!r}, latency {speech_stream.latency:g} s",
            file=sys.stderr,
        )
    try:
        _run(speech_stream, chunks, writer, pacer)
    except BrokenPipeError:  # the reader of standard output has gone: nothing to report
        sys.stderr.close()
        return 0
    if not args.quiet:
        pacer.report()
        if vmc is not None:
            print(f"sent {vmc.n_sent} poses to VMC at {vmc.host}:{vmc.port}", file=sys.stderr)
    return 0


def _run(speech_stream, chunks, writer, pacer):
    try:
        for samples, dropped in chunks:
            pacer.wait_for(len(samples))
            first = speech_stream.n_emitted
            began = time.perf_counter()
            poses = speech_stream.push(samples)
            pacer.count(len(samples), len(poses), time.perf_counter() - began, dropped)
            writer.write(poses, first)
    except KeyboardInterrupt:
        pass
    first = speech_stream.n_emitted
    writer.write(speech_stream.flush(), first)
