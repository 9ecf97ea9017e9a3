<?xml version="1.0"?>
<!-- An empty CF standard name table for the CF checker (cfchecks -s), which otherwise downloads
     the table from cfconventions.org. DSAC's files use no standard_name (nothing in them is a
     geophysical quantity): tests/io/test_cf_conventions.py asserts that, so this table hides no
     check. -->
<standard_name_table><version_number>0</version_number><last_modified>none</last_modified></standard_name_table>
