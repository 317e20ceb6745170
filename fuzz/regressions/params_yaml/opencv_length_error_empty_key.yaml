robqt: concic3
drive:plifie~r: {gain_A_per_V: 2.6, :o -er_V: 2.6, o: -0.03}
