# args: run {scene} --out {tmp}/out --quiet
# exit: 2
# expect: a scene must be a YAML mapping
# absent: {tmp}/out/metrics.json
