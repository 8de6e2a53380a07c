# figaroh identify: base and essential parameters of staubli_tx40 (SI units).
# Shipped copy: written by `figaroh identify models/staubli_tx40/identification.yaml` (2026-12-16),
# folded into the generated module `staubli_tx40_identified` (generated/manifest.txt,
# figaroh-codegen --parameters) and read by tests/it/generated_models.rs.
base_parameters:
- essential: true
  essential_rel_std_percent: 0.49868976059227094
  essential_value: 1.2780998311245353
  expression: Izz1 + 1.0*Ia1 + 1.0*Iyy2 + 1.0*Iyy3 + 0.07*mz3 + 0.05185*m3 + 0.05185*m4 + 0.05185*m5 + 0.05185*m6
  name: Izz1
  nominal: 1.010379750000244
  ols_rel_std_percent: 0.9544187497665217
  ols_value: 1.2467714712598736
  rel_std_percent: 1.003055066277835
  std: 0.012487925059196532
  value: 1.2449889820642726
- essential: true
  essential_rel_std_percent: 0.6794046389244867
  essential_value: 8.00701070126974
  expression: fv1
  name: fv1
  nominal: 8.049999999999343
  ols_rel_std_percent: 0.49115824104693345
  ols_value: 8.099474487035234
  rel_std_percent: 0.6139478873346235
  std: 0.04958250454403457
  value: 8.076011916791618
- essential: true
  essential_rel_std_percent: 2.162325475490209
  essential_value: 7.291899574381245
  expression: fs1
  name: fs1
  nominal: 7.1400000000012565
  ols_rel_std_percent: 1.6448529416520972
  ols_value: 7.004607591565618
  rel_std_percent: 2.046250672849522
  std: 0.14451252294536976
  value: 7.062307901119844
- essential: false
  expression: off1
  name: off1
  nominal: 0.3920000000003185
  ols_rel_std_percent: 14.138286259263337
  ols_value: 0.4394308763126745
  rel_std_percent: 18.35675380163729
  std: 0.07905935856474679
  value: 0.43068267635476637
- essential: true
  essential_rel_std_percent: 1.9737002107078332
  essential_value: -0.4885874278558733
  expression: Ixx2 - 1.0*Iyy2 - 0.050625*m3 - 0.050625*m4 - 0.050625*m5 - 0.050625*m6
  name: Ixx2
  nominal: -0.46482594999977084
  ols_rel_std_percent: 2.113968333224339
  ols_value: -0.4641473032084653
  rel_std_percent: 2.3697780618780353
  std: 0.011041787318459147
  value: -0.4659418321101595
- essential: false
  expression: Ixy2
  name: Ixy2
  nominal: 0.0007848000004526996
  ols_rel_std_percent: 144.82982786781733
  ols_value: 0.003211737388219653
  rel_std_percent: 196.01940632156118
  std: 0.005614716454533811
  value: 0.002864367645988641
- essential: true
  essential_rel_std_percent: 3.7654669512877756
  essential_value: -0.16097540851355263
  expression: Ixz2 - 0.225*mz3 - 0.007875*m3 - 0.007875*m4 - 0.007875*m5 - 0.007875*m6
  name: Ixz2
  nominal: -0.160293599999179
  ols_rel_std_percent: 3.2508605267289883
  ols_value: -0.1577909033693907
  rel_std_percent: 3.7858465535952814
  std: 0.006037534993292603
  value: -0.15947648452785218
- essential: false
  expression: Iyz2
  name: Iyz2
  nominal: -0.0010351999991454661
  ols_rel_std_percent: 70.92375541087955
  ols_value: 0.0054009319193730155
  rel_std_percent: 84.9031491342988
  std: 0.004510742467564514
  value: 0.005312809375809459
- essential: true
  essential_rel_std_percent: 0.5798006471858637
  essential_value: 1.0729787361631071
  expression: Izz2 + 1.0*Ia2 + 0.050625*m3 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Izz2
  nominal: 0.8958547500001913
  ols_rel_std_percent: 0.8210267203794344
  ols_value: 1.0820946460501413
  rel_std_percent: 0.9206163695294315
  std: 0.009947100445932501
  value: 1.080482682598498
- essential: true
  essential_rel_std_percent: 0.533192202609333
  essential_value: 2.1730241033400506
  expression: mx2 + 0.225*m3 + 0.225*m4 + 0.225*m5 + 0.225*m6
  name: mx2
  nominal: 2.397150000000005
  ols_rel_std_percent: 1.8718296633865632
  ols_value: 2.2237613687684625
  rel_std_percent: 2.2015446150198623
  std: 0.048956894824615745
  value: 2.2237521097965147
- essential: false
  expression: my2
  name: my2
  nominal: -0.007199999999997173
  ols_rel_std_percent: 26.66241063870104
  ols_value: 0.13544917286099128
  rel_std_percent: 28.937687227539545
  std: 0.04178490572478056
  value: 0.14439614816561608
- essential: true
  essential_rel_std_percent: 1.117540366630811
  essential_value: 5.455447517996964
  expression: fv2
  name: fv2
  nominal: 5.530000000000701
  ols_rel_std_percent: 0.8131956674338426
  ols_value: 5.535939193844362
  rel_std_percent: 0.9516128331102583
  std: 0.052608971300609035
  value: 5.528400781298996
- essential: true
  essential_rel_std_percent: 1.7741177273382085
  essential_value: 8.374537513637643
  expression: fs2
  name: fs2
  nominal: 8.259999999999112
  ols_rel_std_percent: 1.296796593687495
  ols_value: 8.242187832294928
  rel_std_percent: 1.5419358071254696
  std: 0.12735756536550216
  value: 8.259589327711804
- essential: false
  expression: off2
  name: off2
  nominal: 1.3700000000006745
  ols_rel_std_percent: 36.81608962764033
  ols_value: 1.3413356470203575
  rel_std_percent: 40.8508687351699
  std: 0.5592984245721174
  value: 1.369122473742152
- essential: true
  essential_rel_std_percent: 10.05235095040401
  essential_value: 0.09389196575093843
  expression: Ixx3 - 1.0*Iyy3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Ixx3
  nominal: 0.1251113400003897
  ols_rel_std_percent: 7.655939522876896
  ols_value: 0.12738235428067804
  rel_std_percent: 8.439088976641516
  std: 0.01031769949661296
  value: 0.122260821341868
- essential: false
  expression: Ixy3
  name: Ixy3
  nominal: -0.0001953599998237846
  ols_rel_std_percent: 103.4111757668173
  ols_value: 0.00517971032747045
  rel_std_percent: 744.731351271765
  std: 0.005737372323496936
  value: 0.0007703948965891289
- essential: false
  expression: Ixz3
  name: Ixz3
  nominal: -0.002334960000168709
  ols_rel_std_percent: 251.8752540839784
  ols_value: -0.002422054972410252
  rel_std_percent: 273.386521346775
  std: 0.006254284588421964
  value: -0.0022877077324850136
- essential: false
  expression: Iyz3
  name: Iyz3
  nominal: -0.0020012199999172504
  ols_rel_std_percent: 41.96552206831352
  ols_value: 0.00870750070878039
  rel_std_percent: 51.97364533373702
  std: 0.0036983203184504337
  value: 0.00711576087207758
- essential: true
  essential_rel_std_percent: 4.121419851413236
  essential_value: 0.12695990558353729
  expression: Izz3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Izz3
  nominal: 0.1296323000002494
  ols_rel_std_percent: 7.097773000888289
  ols_value: 0.10770638404602127
  rel_std_percent: 7.404313567359753
  std: 0.007902298437655438
  value: 0.10672560482163991
- essential: false
  expression: mx3
  name: mx3
  nominal: 0.03256000000000257
  ols_rel_std_percent: 33.035593628305705
  ols_value: 0.0689345198964151
  rel_std_percent: 30.657400472488842
  std: 0.022761364555243163
  value: 0.0742442744800513
- essential: true
  essential_rel_std_percent: 1.5553359193086032
  essential_value: -0.5952353886545774
  expression: my3 - 1.0*mz4 - 0.225*m4 - 0.225*m5 - 0.225*m6
  name: my3
  nominal: -0.6772399999999729
  ols_rel_std_percent: 1.9841754377270246
  ols_value: -0.5920549906449016
  rel_std_percent: 1.9105476740342708
  std: 0.011499684374352618
  value: -0.6019051254591379
- essential: true
  essential_rel_std_percent: 4.518310175270186
  essential_value: 0.08154729941408638
  expression: Ia3
  name: Ia3
  nominal: 0.09879999999992292
  ols_rel_std_percent: 6.7677283214068815
  ols_value: 0.09525265209793334
  rel_std_percent: 6.591553903351295
  std: 0.006423149800574931
  value: 0.09744515321810926
- essential: true
  essential_rel_std_percent: 1.5754079979211943
  essential_value: 1.979699722792471
  expression: fv3
  name: fv3
  nominal: 1.9700000000001194
  ols_rel_std_percent: 1.6306768055171215
  ols_value: 1.9635480038615039
  rel_std_percent: 1.4761192015071363
  std: 0.02908031558021094
  value: 1.9700519816095863
- essential: true
  essential_rel_std_percent: 1.6381107114100526
  essential_value: 6.333048667223663
  expression: fs3
  name: fs3
  nominal: 6.339999999999887
  ols_rel_std_percent: 1.6607517500546665
  ols_value: 6.353402169630811
  rel_std_percent: 1.5192540024993846
  std: 0.09605579240394929
  value: 6.322563063577527
- essential: false
  expression: off3
  name: off3
  nominal: 0.325999999999953
  ols_rel_std_percent: 61.987893373839185
  ols_value: 0.30754381481705906
  rel_std_percent: 62.11144178410984
  std: 0.18801714881112372
  value: 0.30270936144848065
- essential: false
  expression: Ixx4 - 1.0*Iyy4 + 1.0*Iyy5
  name: Ixx4
  nominal: 0.001973899999833245
  ols_rel_std_percent: 90.51553403416041
  ols_value: 0.005141097615220981
  rel_std_percent: 90.01180675881872
  std: 0.004337836794592601
  value: 0.004819186449857158
- essential: false
  expression: Ixy4
  name: Ixy4
  nominal: 0.00002895999998071063
  ols_rel_std_percent: 76.17403169666886
  ols_value: -0.0027721456185096425
  rel_std_percent: 26.26375685576739
  std: 0.0018342530800679474
  value: -0.00698397068683323
- essential: false
  expression: Ixz4
  name: Ixz4
  nominal: -0.002549359999987365
  ols_rel_std_percent: 53.70691911048825
  ols_value: -0.0047329774822415915
  rel_std_percent: 250.74334660701538
  std: 0.0020939142173007244
  value: -0.000835082663462441
- essential: false
  expression: Iyz4
  name: Iyz4
  nominal: 0.0007746799999418392
  ols_rel_std_percent: 56.76099728380635
  ols_value: -0.004950003339215139
  rel_std_percent: 38.79661807869915
  std: 0.0020980127427036605
  value: -0.00540772068959163
- essential: false
  expression: Izz4 + 1.0*Iyy5
  name: Izz4
  nominal: 0.005089740000066302
  ols_rel_std_percent: 80.66007775353525
  ols_value: -0.003989051766383331
  rel_std_percent: 277.9541712971932
  std: 0.0022171134874719983
  value: 0.0007976543316924803
- essential: false
  expression: mx4
  name: mx4
  nominal: -0.01448000000000407
  ols_rel_std_percent: 22.478693170607293
  ols_value: -0.025965224954319386
  rel_std_percent: 23.914427383608476
  std: 0.004565274197004553
  value: -0.019090041855376817
- essential: false
  expression: my4 + 1.0*mz5
  name: my4
  nominal: 0.0062199999999860344
  ols_rel_std_percent: 4394.105844145213
  ols_value: 0.000167604325568841
  rel_std_percent: 62.61533063086235
  std: 0.00492850909448312
  value: -0.007871090106571946
- essential: true
  essential_rel_std_percent: 3.715675887910697
  essential_value: 0.03334290706802541
  expression: Ia4
  name: Ia4
  nominal: 0.031300000000041135
  ols_rel_std_percent: 10.662982329295467
  ols_value: 0.03330658196074593
  rel_std_percent: 6.154223092411293
  std: 0.0019517314848034016
  value: 0.03171369408447446
- essential: true
  essential_rel_std_percent: 1.2924022538496203
  essential_value: 1.0955445553302834
  expression: fv4
  name: fv4
  nominal: 1.1100000000001902
  ols_rel_std_percent: 2.924097293954465
  ols_value: 1.0933850947407677
  rel_std_percent: 1.2375744189286262
  std: 0.013568471333687524
  value: 1.0963761957389044
- essential: true
  essential_rel_std_percent: 2.056388403358346
  essential_value: 2.5654734114224906
  expression: fs4
  name: fs4
  nominal: 2.4799999999997433
  ols_rel_std_percent: 4.6635460229176715
  ols_value: 2.5185185129227796
  rel_std_percent: 1.9479994392883235
  std: 0.04932150800030137
  value: 2.5319056569297755
- essential: false
  expression: off4
  name: off4
  nominal: -0.10200000000005259
  ols_rel_std_percent: 66.98690814179696
  ols_value: -0.0904341958312488
  rel_std_percent: 27.38557718840984
  std: 0.024916908649188725
  value: -0.09098551576168383
- essential: false
  expression: Ixx5 - 1.0*Iyy5 + 1.0*Iyy6
  name: Ixx5
  nominal: 0.00034565999999163985
  ols_rel_std_percent: 46.79904074060312
  ols_value: 0.006975115439259141
  rel_std_percent: 85.07800708903483
  std: 0.0019919725088874147
  value: 0.0023413483425896416
- essential: false
  expression: Ixy5
  name: Ixy5
  nominal: -0.000012239999992359746
  ols_rel_std_percent: 172.81707978918763
  ols_value: -0.0008735857687804778
  rel_std_percent: 226.41660967014056
  std: 0.0010110613895057635
  value: 0.00044654912507467894
- essential: false
  expression: Ixz5
  name: Ixz5
  nominal: -4.079999946008081e-6
  ols_rel_std_percent: 83.93528669991696
  ols_value: 0.0019104616806005926
  rel_std_percent: 88.27431446114463
  std: 0.0010487364606980927
  value: 0.0011880426000472778
- essential: false
  expression: Iyz5
  name: Iyz5
  nominal: -3.060000052707441e-6
  ols_rel_std_percent: 41.4694917711506
  ols_value: 0.0035703387131509508
  rel_std_percent: 169.81020750114376
  std: 0.001058319175583188
  value: 0.0006232364892293414
- essential: false
  expression: Izz5 + 1.0*Iyy6
  name: Izz5
  nominal: 0.0013782999999174227
  ols_rel_std_percent: 44.62570628191264
  ols_value: 0.005630854872277519
  rel_std_percent: 158.9311389208962
  std: 0.0022003136150666237
  value: 0.0013844446280359018
- essential: false
  expression: mx5
  name: mx5
  nominal: -0.004079999999977772
  ols_rel_std_percent: 79.56974156654863
  ols_value: 0.006281264743341624
  rel_std_percent: 184.4763371568418
  std: 0.004364667837110137
  value: -0.002365977070218657
- essential: true
  essential_rel_std_percent: 9.09393132660032
  essential_value: -0.0339993361997314
  expression: my5 - 1.0*mz6
  name: my5
  nominal: -0.011460000000025809
  ols_rel_std_percent: 14.080068194230096
  ols_value: -0.03161052923309827
  rel_std_percent: 10.86015028881432
  std: 0.003534931807158787
  value: -0.03254956619522731
- essential: true
  essential_rel_std_percent: 6.280056020987277
  essential_value: 0.04833118781643463
  expression: Ia5
  name: Ia5
  nominal: 0.04680000000006356
  ols_rel_std_percent: 9.968414389672743
  ols_value: 0.04251394580894448
  rel_std_percent: 7.746493042140406
  std: 0.003619711286011614
  value: 0.04672709658836102
- essential: true
  essential_rel_std_percent: 1.8347976225146154
  essential_value: 1.8547153651213677
  expression: fv5
  name: fv5
  nominal: 1.8599999999999401
  ols_rel_std_percent: 2.2005749917877724
  ols_value: 1.8556510759954865
  rel_std_percent: 1.830207209316513
  std: 0.03392689967800739
  value: 1.853719049149485
- essential: true
  essential_rel_std_percent: 2.9819167791909984
  essential_value: 3.0081467216904496
  expression: fs5
  name: fs5
  nominal: 3.0300000000001255
  ols_rel_std_percent: 3.5549027853094297
  ols_value: 3.0224071973378734
  rel_std_percent: 2.9674638520614502
  std: 0.08993529206390592
  value: 3.030712303417927
- essential: false
  expression: off5
  name: off5
  nominal: -0.028799999999901755
  ols_rel_std_percent: 200.7385569510307
  ols_value: 0.03381382031397223
  rel_std_percent: 1971.1551899316964
  std: 0.05591374752572979
  value: -0.002836597940706398
- essential: false
  expression: Ixx6 - 1.0*Iyy6
  name: Ixx6
  nominal: 2.3394047116154226e-14
  ols_rel_std_percent: 38.44722822529945
  ols_value: -0.0033899427766566495
  rel_std_percent: 79.19239875695402
  std: 0.0008618981667923402
  value: -0.0010883597167419498
- essential: false
  expression: Ixy6
  name: Ixy6
  nominal: 2.255516309471256e-14
  ols_rel_std_percent: 659.3803577281393
  ols_value: 0.00010347118451349346
  rel_std_percent: 391.8988669727873
  std: 0.0004551046540383922
  value: -0.00011612808619576687
- essential: false
  expression: Ixz6
  name: Ixz6
  nominal: 4.915614859543505e-16
  ols_rel_std_percent: 66.11791717583439
  ols_value: 0.0014430078320990455
  rel_std_percent: 27.594749997854784
  std: 0.0005982194241245612
  value: 0.0021678740491255285
- essential: false
  expression: Iyz6
  name: Iyz6
  nominal: -1.8541938326761132e-14
  ols_rel_std_percent: 43.1353874838029
  ols_value: 0.0019894993977533156
  rel_std_percent: 62.25851146029823
  std: 0.0005574521876413976
  value: 0.0008953830963287333
- essential: false
  expression: Izz6
  name: Izz6
  nominal: -1.296146156015154e-14
  ols_rel_std_percent: 40.10687534582019
  ols_value: 0.0030687593210924563
  rel_std_percent: 46.26320879423778
  std: 0.0007447987995044718
  value: 0.001609915997865757
- essential: false
  expression: mx6
  name: mx6
  nominal: 1.9616336538771254e-14
  ols_rel_std_percent: 34.118727465064794
  ols_value: -0.008802034169349125
  rel_std_percent: 70.50309592118484
  std: 0.002357517383016236
  value: -0.003343849446911801
- essential: false
  expression: my6
  name: my6
  nominal: 3.0790012971270813e-15
  ols_rel_std_percent: 42.32985529577525
  ols_value: -0.006940986827486392
  rel_std_percent: 50.93293548702556
  std: 0.0022793296584906644
  value: -0.004475158631041973
- essential: true
  essential_rel_std_percent: 6.820084467073485
  essential_value: 0.012632100875998599
  expression: Ia6
  name: Ia6
  nominal: 0.010499999999999137
  ols_rel_std_percent: 23.95768174889639
  ols_value: 0.009273086977289808
  rel_std_percent: 10.082138590201394
  std: 0.0011133429364912357
  value: 0.011042725970591884
- essential: true
  essential_rel_std_percent: 1.268414581719907
  essential_value: 0.6658227128344358
  expression: fv6
  name: fv6
  nominal: 0.6500000000000196
  ols_rel_std_percent: 3.209183188217269
  ols_value: 0.6364279532468525
  rel_std_percent: 1.4416447827597692
  std: 0.009255130770459571
  value: 0.6419841337574359
- essential: false
  expression: fs6
  name: fs6
  nominal: 0.2819999999999756
  ols_rel_std_percent: 52.823431791371036
  ols_value: 0.24993819048373922
  rel_std_percent: 25.488297704143363
  std: 0.07661870547848912
  value: 0.30060346268646265
- essential: false
  expression: off6
  name: off6
  nominal: 0.12699999999996006
  ols_rel_std_percent: 38.595574727963836
  ols_value: 0.16228548144248595
  rel_std_percent: 19.53839291310313
  std: 0.02840528779148505
  value: 0.14538190483637714
- essential: true
  essential_rel_std_percent: 10.736735076195014
  essential_value: 0.010720478661083275
  expression: Iam6
  name: Iam6
  nominal: 0.009640000000004713
  ols_rel_std_percent: 17.526257389877518
  ols_value: 0.010160429454756006
  rel_std_percent: 12.339931095404621
  std: 0.0011799541980451029
  value: 0.009562080929969833
- essential: true
  essential_rel_std_percent: 1.4154774900806752
  essential_value: 0.6088653009154772
  expression: fvm6
  name: fvm6
  nominal: 0.6160000000000092
  ols_rel_std_percent: 2.6722982981780494
  ols_value: 0.5920551640850491
  rel_std_percent: 1.495208159417084
  std: 0.009177539423992133
  value: 0.6137967724554187
- essential: true
  essential_rel_std_percent: 1.928400854449426
  essential_value: 2.131458295754078
  expression: fsm6
  name: fsm6
  nominal: 1.950000000000011
  ols_rel_std_percent: 4.504385793372046
  ols_value: 2.0619500701707896
  rel_std_percent: 3.338713038994187
  std: 0.06626304989419687
  value: 1.9846883850239232
bodies:
- com:
  - 4.517681224299393e-20
  - 0.03625353889141618
  - -0.04526915588555434
  defect: null
  ellipsoid:
    axes:
    - - 1.0
      - 0.0
      - -0.0
    - - 0.0
      - 0.4217307497155848
      - 0.9067211118885072
    - - 0.0
      - -0.9067211118885072
      - 0.4217307497155848
    center:
    - 0.0
    - 0.010000000000000002
    - -0.021500000000000002
    com_level: 0.0688013122764689
    margin: 0.23593047030524494
    semi_axes:
    - 0.08615754866932623
    - 0.15692746613515085
    - 0.08615754866932623
    source: kinematic
  entropic_distance_to_nominal: 0.44817361875649553
  implausible: null
  joint: joint_1
  mass: 12.481121851801259
  min_pseudo_inertia_eigenvalue: 0.018788460790081396
  moment_ratio: 0.675489001567459
  nominal_com:
  - 0.0
  - 0.02
  - -0.043
  nominal_mass: 10.5
  nominal_principal_moments:
  - 0.03429179606750063
  - 0.047708203932499374
  - 0.05500000000000001
  physical: true
  plausible: true
  principal_moments:
  - 0.049181665620428465
  - 0.06120423657422757
  - 0.07280898061449317
  triangle_margin: 0.5161028387297995
- com:
  - 0.005092037033011822
  - 0.01565326110663442
  - 0.13710811702292783
  defect: null
  ellipsoid:
    axes:
    - - 0.939840553848365
      - -0.3416030886471997
      - 0.00265766226079095
    - - -0.0033388973013814315
      - -0.016964998988815996
      - -0.9998505091132976
    - - 0.3415971093361445
      - 0.939691182589261
      - -0.017084971676513364
    center:
    - 0.09734686073514068
    - -0.000752548793758797
    - 0.05918367274466148
    com_level: 0.09721807844296484
    margin: 5.092102056509332e-9
    semi_axes:
    - 0.5854674300547011
    - 0.40096949982766883
    - 0.1311501127280309
    source: kinematic
  entropic_distance_to_nominal: 31.908770524562073
  implausible: null
  joint: joint_2
  mass: 7.972301345644331
  min_pseudo_inertia_eigenvalue: 0.003314777730446063
  moment_ratio: 0.43994981064159516
  nominal_com:
  - 0.109
  - -0.002
  - 0.134
  nominal_mass: 3.6
  nominal_principal_moments:
  - 0.008871500391912219
  - 0.038000000000000006
  - 0.04012849960808779
  physical: true
  plausible: true
  principal_moments:
  - 0.09360429602493207
  - 0.12591239913234575
  - 0.2127613054053267
  triangle_margin: 0.03175102605749491
- com:
  - 0.011808891442641845
  - -0.010777814039274997
  - 0.05448802317440429
  defect: null
  ellipsoid:
    axes:
    - - -0.010001018804503844
      - 0.9814905920256985
      - 0.19124904545621974
    - - -0.9986355100360034
      - 8.196568423990414e-17
      - -0.05222181627568804
    - - -0.051255221373082464
      - -0.19151035941964922
      - 0.9801513579631225
    center:
    - 0.002876420592094523
    - -0.10919319921429768
    - 0.014741655534484404
    com_level: 0.2608268037511663
    margin: 0.4621041909000877
    semi_axes:
    - 0.27510959583433414
    - 0.061627090857752545
    - 0.09958358665810019
    source: kinematic
  entropic_distance_to_nominal: 2.051830206524177
  implausible: null
  joint: joint_3
  mass: 6.112276964808931
  min_pseudo_inertia_eigenvalue: 0.0008725163567045798
  moment_ratio: 0.16695407191949185
  nominal_com:
  - 0.008
  - 0.006
  - 0.041
  nominal_mass: 4.07
  nominal_principal_moments:
  - 0.0037573593128807183
  - 0.012000000000000004
  - 0.012242640687119295
  physical: true
  plausible: true
  principal_moments:
  - 0.0026329952166803164
  - 0.014882915659895826
  - 0.015770775677456925
  triangle_margin: 0.11065626921659599
- com:
  - -0.010006587586932094
  - -0.009117111192350034
  - -0.12586320696209655
  defect: null
  ellipsoid:
    axes:
    - - 0.037350568372008654
      - -0.9993022240755236
      - 0.0
    - - -0.018675284186004355
      - -0.0006980195400859337
      - -0.9998253580147355
    - - 0.9991277039512318
      - 0.03734404539459741
      - -0.01868832444887325
    center:
    - -0.002
    - 0.0010000000000000109
    - -0.053500000000000006
    com_level: 0.26289481707209716
    margin: 1.3519404487622675e-6
    semi_axes:
    - 0.1577787471710479
    - 0.05526570529623022
    - 0.05526570529623025
    source: kinematic
  entropic_distance_to_nominal: 1.9812690957902133
  implausible: null
  joint: joint_4
  mass: 2.2224393517114276
  min_pseudo_inertia_eigenvalue: 0.0001871147046232028
  moment_ratio: 0.19367004807992425
  nominal_com:
  - -0.004
  - 0.002
  - -0.107
  nominal_mass: 3.62
  nominal_principal_moments:
  - 0.0039009804864072136
  - 0.013000000000000003
  - 0.014099019513592782
  physical: true
  plausible: true
  principal_moments:
  - 0.0030677633429275876
  - 0.013146750399133853
  - 0.01584015377360559
  triangle_margin: 0.02363360695902128
- com:
  - -0.001182106142227325
  - -0.01830675538914439
  - 0.016196644370432306
  defect: null
  ellipsoid:
    axes:
    - - 0.7844645405527361
      - -0.6201736729460423
      - 0.0
    - - 0.5883484054145521
      - 0.7442084075352506
      - -0.31622776601683794
    - - 0.19611613513818404
      - 0.2480694691784169
      - 0.9486832980505138
    center:
    - -0.002
    - -0.0015
    - -0.0004999999999999999
    com_level: 0.22254403429872274
    margin: 0.3982838178788035
    semi_axes:
    - 0.05441588043316393
    - 0.05
    - 0.05
    source: kinematic
  entropic_distance_to_nominal: 1.394779430124271
  implausible: null
  joint: joint_5
  mass: 0.8461106490451507
  min_pseudo_inertia_eigenvalue: 0.00020837446780113295
  moment_ratio: 0.7881897422693431
  nominal_com:
  - -0.004
  - -0.003
  - -0.001
  nominal_mass: 1.02
  nominal_principal_moments:
  - 0.001
  - 0.001
  - 0.001
  physical: true
  plausible: true
  principal_moments:
  - 0.0005057429580105071
  - 0.0005527449938239396
  - 0.0006416512812693809
  triangle_margin: 0.6496311668550501
- com:
  - -0.010060139296658267
  - -0.004717393264385633
  - 0.026195874662393863
  defect: null
  ellipsoid:
    axes:
    - - 1.0
      - 0.0
      - 0.0
    - - 0.0
      - 1.0
      - 0.0
    - - 0.0
      - 0.0
      - 1.0
    center:
    - 0.0
    - 0.0
    - 0.021
    com_level: 0.05300284799642099
    margin: 0.8884049363604007
    semi_axes:
    - 0.05
    - 0.05
    - 0.08637306695894642
    source: kinematic
  entropic_distance_to_nominal: null
  implausible: null
  joint: joint_6
  mass: 0.5808157816181629
  min_pseudo_inertia_eigenvalue: 0.000027560007186496136
  moment_ratio: 0.5719946969291788
  nominal_com:
  - 0.0
  - 0.0
  - 0.042
  nominal_mass: 0.2
  nominal_principal_moments:
  - 0.0
  - 0.0
  - 0.0
  physical: true
  plausible: true
  principal_moments:
  - 0.00005839475869202733
  - 0.00009881537608976185
  - 0.00010208968545604792
  triangle_margin: 0.5399218253980413
coupled_motors:
- joints:
  - joint: joint_5
    ratio: 1.0
  - joint: joint_6
    ratio: 1.0
  motor: 6
essential_parameters:
- expression: Izz1 + 1.0*Ia1 + 1.0*Iyy2 + 1.0*Iyy3 + 0.07*mz3 + 0.05185*m3 + 0.05185*m4 + 0.05185*m5 + 0.05185*m6
  name: Izz1
  ols_rel_std_percent: 0.36465717666994746
  ols_value: 1.2756352138937044
  rel_std_percent: 0.49868976059227094
  value: 1.2780998311245353
- expression: fv1
  name: fv1
  ols_rel_std_percent: 0.48557574662252845
  ols_value: 8.006709551859721
  rel_std_percent: 0.6794046389244867
  value: 8.00701070126974
- expression: fs1
  name: fs1
  ols_rel_std_percent: 1.5449907559567535
  ols_value: 7.292491469295053
  rel_std_percent: 2.162325475490209
  value: 7.291899574381245
- expression: Ixx2 - 1.0*Iyy2 - 0.050625*m3 - 0.050625*m4 - 0.050625*m5 - 0.050625*m6
  name: Ixx2
  ols_rel_std_percent: 1.415071554864918
  ols_value: -0.4908644488763608
  rel_std_percent: 1.9737002107078332
  value: -0.4885874278558733
- expression: Ixz2 - 0.225*mz3 - 0.007875*m3 - 0.007875*m4 - 0.007875*m5 - 0.007875*m6
  name: Ixz2
  ols_rel_std_percent: 2.7014195363117848
  ols_value: -0.16263028959910383
  rel_std_percent: 3.7654669512877756
  value: -0.16097540851355263
- expression: Izz2 + 1.0*Ia2 + 0.050625*m3 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Izz2
  ols_rel_std_percent: 0.4213551194149498
  ols_value: 1.0731000277117222
  rel_std_percent: 0.5798006471858637
  value: 1.0729787361631071
- expression: mx2 + 0.225*m3 + 0.225*m4 + 0.225*m5 + 0.225*m6
  name: mx2
  ols_rel_std_percent: 0.38700242743864854
  ols_value: 2.1729089340277175
  rel_std_percent: 0.533192202609333
  value: 2.1730241033400506
- expression: fv2
  name: fv2
  ols_rel_std_percent: 0.8123374546829506
  ols_value: 5.45900313692389
  rel_std_percent: 1.117540366630811
  value: 5.455447517996964
- expression: fs2
  name: fs2
  ols_rel_std_percent: 1.2870267533762563
  ols_value: 8.369218544525884
  rel_std_percent: 1.7741177273382085
  value: 8.374537513637643
- expression: Ixx3 - 1.0*Iyy3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Ixx3
  ols_rel_std_percent: 7.272344987208799
  ols_value: 0.10467579599022468
  rel_std_percent: 10.05235095040401
  value: 0.09389196575093843
- expression: Izz3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6
  name: Izz3
  ols_rel_std_percent: 3.5764565873895005
  ols_value: 0.12657125823618703
  rel_std_percent: 4.121419851413236
  value: 0.12695990558353729
- expression: my3 - 1.0*mz4 - 0.225*m4 - 0.225*m5 - 0.225*m6
  name: my3
  ols_rel_std_percent: 1.3310997684454215
  ols_value: -0.5915855284260393
  rel_std_percent: 1.5553359193086032
  value: -0.5952353886545774
- expression: Ia3
  name: Ia3
  ols_rel_std_percent: 4.42235930071165
  ols_value: 0.08165860220045217
  rel_std_percent: 4.518310175270186
  value: 0.08154729941408638
- expression: fv3
  name: fv3
  ols_rel_std_percent: 1.6424484825229353
  ols_value: 1.9803319196648528
  rel_std_percent: 1.5754079979211943
  value: 1.979699722792471
- expression: fs3
  name: fs3
  ols_rel_std_percent: 1.71049719730947
  ols_value: 6.3277799994160695
  rel_std_percent: 1.6381107114100526
  value: 6.333048667223663
- expression: Ia4
  name: Ia4
  ols_rel_std_percent: 8.582011393797256
  ols_value: 0.03331638550680517
  rel_std_percent: 3.715675887910697
  value: 0.03334290706802541
- expression: fv4
  name: fv4
  ols_rel_std_percent: 2.9706757960338552
  ols_value: 1.0962483326766483
  rel_std_percent: 1.2924022538496203
  value: 1.0955445553302834
- expression: fs4
  name: fs4
  ols_rel_std_percent: 4.708712058204935
  ols_value: 2.5613716155968707
  rel_std_percent: 2.056388403358346
  value: 2.5654734114224906
- expression: my5 - 1.0*mz6
  name: my5
  ols_rel_std_percent: 9.495952499966291
  ols_value: -0.03548962049941755
  rel_std_percent: 9.09393132660032
  value: -0.0339993361997314
- expression: Ia5
  name: Ia5
  ols_rel_std_percent: 7.558115902096392
  ols_value: 0.048171720492254974
  rel_std_percent: 6.280056020987277
  value: 0.04833118781643463
- expression: fv5
  name: fv5
  ols_rel_std_percent: 2.227241361526414
  ols_value: 1.8413187994260294
  rel_std_percent: 1.8347976225146154
  value: 1.8547153651213677
- expression: fs5
  name: fs5
  ols_rel_std_percent: 3.547717986116271
  ols_value: 3.0475209708368927
  rel_std_percent: 2.9819167791909984
  value: 3.0081467216904496
- expression: Ia6
  name: Ia6
  ols_rel_std_percent: 15.480681055454728
  ols_value: 0.012577771457877432
  rel_std_percent: 6.820084467073485
  value: 0.012632100875998599
- expression: fv6
  name: fv6
  ols_rel_std_percent: 2.553997712163238
  ols_value: 0.6651365749793956
  rel_std_percent: 1.268414581719907
  value: 0.6658227128344358
- expression: Iam6
  name: Iam6
  ols_rel_std_percent: 14.815569042213527
  ols_value: 0.011694811574132491
  rel_std_percent: 10.736735076195014
  value: 0.010720478661083275
- expression: fvm6
  name: fvm6
  ols_rel_std_percent: 2.5459308560050866
  ols_value: 0.5871155810079124
  rel_std_percent: 1.4154774900806752
  value: 0.6088653009154772
- expression: fsm6
  name: fsm6
  ols_rel_std_percent: 3.494734061139422
  ols_value: 2.1334633368674583
  rel_std_percent: 1.928400854449426
  value: 2.131458295754078
non_physical_bodies: []
robot: staubli_tx40
solver: wls
standard_parameters:
  max_base_deviation_sigma: 3.3479384253778584
  method: 'the standard parameters minimising the WLS-weighted torque error plus alpha times the squared distance to the nominal ones, every body''s pseudo-inertia positive semidefinite and the project''s physical constraints (the physical solver''s, for every solver); `max_base_deviation_sigma`: how far their base values are from the reported base parameters; `recoverable`: the base parameters fix the value alone'
  parameters:
  - name: Ixx1
    nominal: 0.0786145
    recoverable: false
    value: 0.11479067624080497
  - name: Ixy1
    nominal: 0.0
    recoverable: false
    value: -4.8184901224649625e-20
  - name: Ixz1
    nominal: 0.0
    recoverable: false
    value: 3.085164398316882e-20
  - name: Iyy1
    nominal: 0.0664145
    recoverable: false
    value: 0.07820620099276791
  - name: Iyz1
    nominal: 0.012029999999999999
    recoverable: false
    value: 0.02592052456595873
  - name: Izz1
    nominal: 0.039200000000000006
    recoverable: false
    value: 0.07416139682819985
  - name: mx1
    nominal: 0.0
    recoverable: false
    value: 5.638572984807542e-19
  - name: my1
    nominal: 0.21
    recoverable: false
    value: 0.45248483646278126
  - name: mz1
    nominal: -0.45149999999999996
    recoverable: false
    value: -0.5650098507357898
  - name: m1
    nominal: 10.5
    recoverable: false
    value: 12.481121851801259
  - name: Ia1
    nominal: 0.362
    recoverable: false
    value: 0.36304260598730725
  - name: fv1
    nominal: 8.05
    recoverable: true
    value: 8.050233161961206
  - name: fs1
    nominal: 7.14
    recoverable: true
    value: 7.139822557627245
  - name: off1
    nominal: 0.392
    recoverable: true
    value: 0.3924560658061415
  - name: Ixx2
    nominal: 0.10265600000000003
    recoverable: false
    value: 0.2775668422651365
  - name: Ixy2
    nominal: 0.0007848000001420012
    recoverable: true
    value: 0.0018294225565612075
  - name: Ixz2
    nominal: -0.052581599999990215
    recoverable: false
    value: -0.005230511026811602
  - name: Iyy2
    nominal: 0.11641320000000001
    recoverable: false
    value: 0.2476273684158396
  - name: Iyz2
    nominal: -0.0010352
    recoverable: true
    value: 0.0037406372382814204
  - name: Izz2
    nominal: 0.082786
    recoverable: false
    value: 0.21114081281079145
  - name: mx2
    nominal: 0.3924
    recoverable: false
    value: 0.04059525369035091
  - name: my2
    nominal: -0.007200000000000001
    recoverable: true
    value: 0.12479251458414366
  - name: mz2
    nominal: 0.48240000000000005
    recoverable: false
    value: 1.093067225840648
  - name: m2
    nominal: 3.6
    recoverable: false
    value: 7.972301345644331
  - name: Ia2
    nominal: 0.362
    recoverable: false
    value: 0.36927670568111315
  - name: fv2
    nominal: 5.53
    recoverable: true
    value: 5.52887939613139
  - name: fs2
    nominal: 8.26
    recoverable: true
    value: 8.25987973878254
  - name: off2
    nominal: 1.37
    recoverable: true
    value: 1.3701427337657917
  - name: Ixx3
    nominal: 0.018988190000000002
    recoverable: false
    value: 0.0345223636859445
  - name: Ixy3
    nominal: -0.00019536000000000003
    recoverable: true
    value: 0.001130645617734059
  - name: Ixz3
    nominal: -0.0023349599999951034
    recoverable: true
    value: -0.004764641945922426
  - name: Iyy3
    nominal: 0.019102150000000002
    recoverable: false
    value: 0.0335293751291828
  - name: Iyz3
    nominal: -0.002001220000004897
    recoverable: true
    value: 0.005761881506692485
  - name: Izz3
    nominal: 0.004407
    recoverable: false
    value: 0.00465370477328006
  - name: mx3
    nominal: 0.032560000000000006
    recoverable: true
    value: 0.07217921514478906
  - name: my3
    nominal: 0.02442
    recoverable: false
    value: -0.06587698448325487
  - name: mz3
    nominal: 0.16687000000000002
    recoverable: false
    value: 0.3330458889068866
  - name: m3
    nominal: 4.07
    recoverable: false
    value: 6.112276964808931
  - name: Ia3
    nominal: 0.0988
    recoverable: true
    value: 0.09502380188747132
  - name: fv3
    nominal: 1.97
    recoverable: true
    value: 1.9700355727704806
  - name: fs3
    nominal: 6.34
    recoverable: true
    value: 6.340050445976275
  - name: off3
    nominal: 0.326
    recoverable: true
    value: 0.32524858716590377
  - name: Ixx4
    nominal: 0.05545986
    recoverable: false
    value: 0.050421037972994576
  - name: Ixy4
    nominal: 0.000028959999995103415
    recoverable: true
    value: -0.0013173583166686902
  - name: Ixz4
    nominal: -0.00254936
    recoverable: true
    value: -0.00197017809818682
  - name: Iyy4
    nominal: 0.0545033
    recoverable: false
    value: 0.04913284252707259
  - name: Iyz4
    nominal: 0.0007746800000048966
    recoverable: true
    value: -0.0040664784959862175
  - name: Izz4
    nominal: 0.0040724
    recoverable: false
    value: 0.0037290809442066114
  - name: mx4
    nominal: -0.014480000000000002
    recoverable: true
    value: -0.022239034029544982
  - name: my4
    nominal: 0.007240000000000001
    recoverable: false
    value: -0.02026222668780741
  - name: mz4
    nominal: -0.38734
    recoverable: false
    value: -0.2797233440851631
  - name: m4
    nominal: 3.62
    recoverable: false
    value: 2.2224393517114276
  - name: Ia4
    nominal: 0.0313
    recoverable: true
    value: 0.029678023495029085
  - name: fv4
    nominal: 1.11
    recoverable: true
    value: 1.110034052697914
  - name: fs4
    nominal: 2.48
    recoverable: true
    value: 2.483456538948849
  - name: off4
    nominal: -0.102
    recoverable: true
    value: -0.09879801289114494
  - name: Ixx5
    nominal: 0.0010102
    recoverable: false
    value: 0.0010361827432194394
  - name: Ixy5
    nominal: -0.000012240000000000001
    recoverable: true
    value: -0.000053685910295422494
  - name: Ixz5
    nominal: -4.080000000000001e-6
    recoverable: true
    value: 0.000031897060110297175
  - name: Iyy5
    nominal: 0.00101734
    recoverable: false
    value: 0.0008509048689932656
  - name: Iyz5
    nominal: -3.0600000000000003e-6
    recoverable: true
    value: 0.0002718669209620908
  - name: Izz5
    nominal: 0.0010255
    recoverable: false
    value: 0.0008264653474722223
  - name: mx5
    nominal: -0.00408
    recoverable: true
    value: -0.001000192595240221
  - name: my5
    nominal: -0.0030600000000000002
    recoverable: false
    value: -0.01548954068421977
  - name: mz5
    nominal: -0.00102
    recoverable: false
    value: 0.013704153280619965
  - name: m5
    nominal: 1.02
    recoverable: false
    value: 0.8461106490451507
  - name: Ia5
    nominal: 0.0468
    recoverable: true
    value: 0.046684294905528737
  - name: fv5
    nominal: 1.86
    recoverable: true
    value: 1.8588232126738478
  - name: fs5
    nominal: 3.03
    recoverable: true
    value: 3.0298003042443993
  - name: off5
    nominal: -0.0288
    recoverable: true
    value: -0.027739852884023128
  - name: Ixx6
    nominal: 0.00035280000000000006
    recoverable: false
    value: 0.0005065761087444727
  - name: Ixy6
    nominal: 0.0
    recoverable: true
    value: -0.000027827925861871318
  - name: Ixz6
    nominal: 0.0
    recoverable: true
    value: 0.00016507225229098912
  - name: Iyy6
    nominal: 0.00035280000000000006
    recoverable: false
    value: 0.0005589566053648676
  - name: Iyz6
    nominal: 0.0
    recoverable: true
    value: 0.00007522373117113536
  - name: Izz6
    nominal: 0.0
    recoverable: true
    value: 0.00013432165625947506
  - name: mx6
    nominal: 0.0
    recoverable: true
    value: -0.005843087668776167
  - name: my6
    nominal: 0.0
    recoverable: true
    value: -0.0027399364560543983
  - name: mz6
    nominal: 0.008400000000000001
    recoverable: false
    value: 0.015214977417209723
  - name: m6
    nominal: 0.2
    recoverable: false
    value: 0.5808157816181629
  - name: Ia6
    nominal: 0.0105
    recoverable: true
    value: 0.012385691684221874
  - name: fv6
    nominal: 0.65
    recoverable: true
    value: 0.6497873890321232
  - name: fs6
    nominal: 0.282
    recoverable: true
    value: 0.2840002455108136
  - name: off6
    nominal: 0.127
    recoverable: true
    value: 0.12763824855824354
  - name: Iam6
    nominal: 0.00964
    recoverable: true
    value: 0.010350269499123271
  - name: fvm6
    nominal: 0.616
    recoverable: true
    value: 0.6190811431365363
  - name: fsm6
    nominal: 1.95
    recoverable: true
    value: 1.9520712528432513
status: solved
tls: null
