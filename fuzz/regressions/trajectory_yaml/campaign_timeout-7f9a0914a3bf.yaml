%YAML:1.0
 of DES„pe:m: 4
off--
#setæm: 0
 ML