# fleetmap-merger (issue 4). Nothing is built here yet; see README.md.
