# A compose file with two planted mistakes for check_pma_commands.py: a misspelt option of a service's command
# and an option the subcommand does not have, behind an anchor's entrypoint.
x-tool: &tool
  entrypoint: ["pma", "disturb", "--domain", "${PMA_DOMAIN:-0}"]

services:
  plant:
    image: pma
    command: ["plant", "--domian", "${PMA_DOMAIN:-0}"]
  controller:
    image: pma
    command: ["controller", "--run-prefix", "w-"]
  disturb:
    <<: *tool
    command: ["--run", "r", "--pace", "10"]
