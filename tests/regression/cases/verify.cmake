# `cohflow verify` against a DEM layer at rest (the shipped Bo = 40 plane):
# said so, no relative errors (prm/verify_at_rest.sh).
cohflow_script_test(verify_at_rest verify_at_rest.sh 300)
# Every shipped verification case runs on its shipped DEM flow
# (prm/verify_shipped.sh).
cohflow_script_test(verify_shipped_cases verify_shipped.sh 600)
