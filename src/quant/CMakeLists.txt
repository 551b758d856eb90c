# quant: placeholder until its issue lands.
