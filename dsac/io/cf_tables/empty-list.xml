<?xml version="1.0"?>
<!-- An empty CF area type / standardized region table for the CF checker (cfchecks -a, -r):
     DSAC's files use neither (tests/io/test_cf_conventions.py asserts that; dsac check-cf passes it). -->
<table><version_number>0</version_number><date>none</date></table>
