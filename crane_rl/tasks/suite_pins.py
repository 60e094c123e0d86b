"""The sha256 of every shipped suite file, pinned in the package's code.

A frozen suite is its file's bytes: results record the file's hash and the leaderboard compares
them. These pins close the other door: an edited suite file (even with its results re-made to
match) is refused by :func:`crane_rl.tasks.suites.load_suite`, so a changed suite must be saved
under a new name. Regenerate this file only when a new suite is added (``tools/pin_suites.py``).
"""

SUITE_SHA256 = {
    "ship_ood": "7079e509320873546133dd24dc0a9bd26462f1c2587041f3074fbcfa5a0eada9",
    "ship_quick": "a724fdd2acb433927a6a8cf54c614e570016df891989b4d4e0bac16035d0bd40",
    "ship_test": "66b923714be0e5c7018701e8c371c5f1bb3afa4bd4d232ffba5868063142d3e4",
    "ship_train": "3e630d55e150c50abb439c5db0cc965279038e6a69e0d259af9874f65c632351",
    "ship_v1_ood": "23763798b6e9e6129c148dbe0fe32d071a0f16d474a899894e16a4e320b9894e",
    "ship_v1_quick": "5819f211e836e2307db07cc8539fab62bec84a9928b9b15b1b4b0708a77a695d",
    "ship_v1_robust": "2fc41b925f47134d7dc2a86dc11c1810339e7cc68f7a96a8e71fef4fc4a2c1ed",
    "ship_v1_test": "85806c181e7840d8d79cd7898db323190e087f967fa1f9ec1d9a4207ac21d5af",
    "ship_v1_train": "b3c704bd92b081dc12c386a2bb3e803adf68680a342377776a72389b91b99c6e",
    "ship_v1_val": "cb255f7e507f2b9deadc3826fde1519496a2d832b579fa36558a0d58b6b66934",
    "ship_val": "c69c9c4fa67e73c2fc1760f990071f4ec6d12eeb3be2913c4904d978512bef9e",
    "tower_ood": "7bfc71ef352d8c3fa7086d56d9269ae8ee9760c2554d2eb896c61392bc02c6de",
    "tower_quick": "42b6559b1aade7d35783e78bd55664ac17947171ca8e2814e2059f0dae9da685",
    "tower_test": "176ed10c85728e6b558c647013d3e8f29e93fd67c0c9041bb3019df4d66366c2",
    "tower_train": "fe8cbcd1f394417c628e6f054da7399723b2a8ed82fa43a446139fa782161ef4",
    "tower_v1_ood": "32a5d9889d0135adcda38662eef6697307ab1a0ad90acacc3091e9dbf04fbef3",
    "tower_v1_quick": "199fe40623bc102a555a9260e013e7405431a2dee8b23eaffedcf87a46d05c60",
    "tower_v1_robust": "91e7d02c69d63a75fe33137e6522fe1711953cee12c0d0aeb00ea9e77b7365a7",
    "tower_v1_test": "640c1e691443501b8ba507f10d974ba497804763b162d417274a2e8bc9d4bbbe",
    "tower_v1_train": "07060787bb9898613583ee955c5aae1e93cdf75867ff115d5d80b3d832bdfaa4",
    "tower_v1_val": "7cdecda533c852e52b832573de546c67dcbfb0038c6aec3980cc9c07e994852b",
    "tower_val": "6b856cb5688cf7b198764739170329d64b7b824bcae944220f38b36927b6ec10",
}
