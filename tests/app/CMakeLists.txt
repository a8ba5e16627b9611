# Tests of the lightwell executable's jobs (batch solves).
