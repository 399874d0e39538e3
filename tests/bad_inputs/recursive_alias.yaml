# args: run {scene} --out {tmp}/out --quiet
# exit: 2
# expect: recursive_alias.yaml:6:
# expect: the document nests deeper than 64 levels (an alias used inside its own anchor?)
# absent: {tmp}/out
a: &a [x, *a]
