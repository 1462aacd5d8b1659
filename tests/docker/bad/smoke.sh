#!/usr/bin/env bash
# Two more planted mistakes: a subcommand pma does not have, and a compose run of a tool with a wrong option.
pma simulat scenarios/03_pma_reference_1.yaml   # a comment: pma nothing --here is not checked
compose run --rm -T disturb --run r --profile step --windows 1:2
