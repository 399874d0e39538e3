# args: validate {scene}
# exit: 2
# expect: preset_cross_field.yaml:8:
# expect: r_alpha must exceed d_alpha
# A controller preset whose declarations all hold but whose cross-field check (in the plugin's
# configure) fails: validate builds it as a group's controller, as a scene would.
type: olfati_saber
r_alpha: 0.4
d_alpha: 0.45
