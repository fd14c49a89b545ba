payload: {type: fdr, antennas: 99}
ground_nodes: {count: 2, positions_m: [[1, 2]]}
uav: [1, 2
