#!/usr/bin/env bash
# VTK snapshots and the movie: a run with --dump gives the same profile as without; VTK's own
# readers (python3-vtk9) read every snapshot back with the run's counts, fields and times; the
# movie is a playable MP4 with one frame per snapshot; an obstacle is drawn as its circle. Exit 77 (skipped) without VTK or ffmpeg.
source "$(dirname "$0")/cli_preamble.sh" "$@"
/usr/bin/python3 -c "import vtk" 2>/dev/null || { echo "SKIP: python3-vtk9 missing (apt-get install python3-vtk9)"; exit 77; }
command -v ffprobe > /dev/null || { echo "SKIP: ffmpeg missing (apt-get install ffmpeg)"; exit 77; }

sets=(--set silo.width=12 --set silo.outlet.width=5 --set grains.count=200 --set ensemble.members=1
      --set filling.max_settle_time=1.5 --set time.transient=0.5 --set time.duration=1 --quiet
      --set 'silo.obstacles=[{"x": 0.5, "y": 6, "diameter": 2}]')
"$silo" run "$src/scenarios/demo.json" "${sets[@]}" --out "$tmp/plain" > /dev/null 2>&1 || fail "plain run"
"$silo" run "$src/scenarios/demo.json" "${sets[@]}" --out "$tmp/dumped" --dump 500 > /dev/null 2>&1 || fail "dumped run"
cmp -s "$tmp/plain/profile.csv" "$tmp/dumped/profile.csv" || fail "--dump changed the run"
/usr/bin/python3 "$src/tests/vtk_read_back.py" "$tmp/dumped" 200 500 1e-4 1 || exit 1  # the counts against the steps; the obstacle a circle
snapshots=$(ls "$tmp/dumped/dump"/grains_*.vtp | wc -l)

"$silo" movie "$tmp/dumped" --fps 20 --height 240 > "$tmp/movie.log" || fail "movie: $(cat "$tmp/movie.log")"
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/dumped/movie.mp4")
[[ "$frames" -eq $snapshots ]] || fail "movie has $frames frames, expected $snapshots"
duration=$(ffprobe -v error -show_entries format=duration -of csv=p=0 "$tmp/dumped/movie.mp4")
awk -v d="$duration" -v n="$snapshots" 'BEGIN { exit !(d > 0.95 * n / 20 && d < 1.05 * n / 20 + 0.1) }' || fail "movie lasts $duration s"
[[ -s "$tmp/dumped/last_frame.png" ]] || fail "no last frame"
out=$("$silo" movie "$tmp/plain" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "it has no dump/grains.pvd" <<<"$out" || fail "movie of a run without snapshots: $rc $out"
echo ok
