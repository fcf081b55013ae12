# People who give up the weight and never let go: the 60 offers of hold_on_workspace60.yaml, each
# person's support yielding to the robot's lift (support_yield_time 0.3 s, docs/sim.md) while
# their grip stays closed forever. They carry little or none of the weight once the robot has
# lifted, so only a test that moves the rod tells them from a free rod. Every trial should end in
# the passing timeout with the hand opened and the robot retracted empty, never pulled.
name: hold_on_yielding60
base:
  human: {hold_forever: true, support_yield_time: 0.3}
offers:
  - position: [0.4217, 0.5389, 0.2240]
    axis: [-0.1270, 0.4724, 0.8722]
    label: workspace-0001
  - position: [0.6463, -0.3231, 0.3637]
    axis: [0.3250, -0.4000, 0.8569]
    label: workspace-0002
  - position: [0.4435, 0.1564, 0.4333]
    axis: [0.2863, 0.1363, 0.9484]
    label: workspace-0003
  - position: [0.2952, -0.5392, 0.3797]
    axis: [-0.3176, 0.6242, 0.7138]
    label: workspace-0004
  - position: [0.3964, -0.4616, 0.8257]
    axis: [-0.1529, 0.2453, 0.9573]
    label: workspace-0005
  - position: [0.7656, -0.0619, 0.1699]
    axis: [0.2096, -0.5170, 0.8299]
    label: workspace-0006
  - position: [0.1229, -0.4490, 0.7279]
    axis: [0.2289, -0.4701, 0.8524]
    label: workspace-0007
  - position: [0.3475, -0.3296, 0.9022]
    axis: [-0.1624, -0.5727, 0.8035]
    label: workspace-0008
  - position: [0.6706, 0.1283, 0.3172]
    axis: [-0.5233, 0.3428, 0.7802]
    label: workspace-0009
  - position: [0.3254, 0.1613, 0.3391]
    axis: [-0.2568, 0.1040, 0.9608]
    label: workspace-0010
  - position: [0.2400, -0.0244, 0.5127]
    axis: [0.2928, 0.5944, 0.7490]
    label: workspace-0011
  - position: [0.6491, 0.2686, 0.3553]
    axis: [-0.0191, -0.1856, 0.9824]
    label: workspace-0012
  - position: [0.2483, 0.3882, 0.8274]
    axis: [0.5851, 0.1017, 0.8045]
    label: workspace-0013
  - position: [0.4536, -0.4640, 0.2381]
    axis: [0.1628, -0.4946, 0.8537]
    label: workspace-0014
  - position: [0.7274, -0.1482, 0.3896]
    axis: [-0.0694, -0.6898, 0.7206]
    label: workspace-0015
  - position: [0.2106, -0.7634, 0.2562]
    axis: [0.5068, -0.1884, 0.8412]
    label: workspace-0016
  - position: [0.2776, 0.4642, 0.3255]
    axis: [-0.2509, -0.6090, 0.7525]
    label: workspace-0017
  - position: [0.6672, 0.1248, 0.4245]
    axis: [-0.5257, -0.1251, 0.8414]
    label: workspace-0018
  - position: [0.3672, 0.6321, 0.1886]
    axis: [-0.1787, -0.5166, 0.8374]
    label: workspace-0019
  - position: [0.2476, -0.4076, 0.3635]
    axis: [0.5558, -0.2026, 0.8063]
    label: workspace-0020
  - position: [0.4108, -0.0509, 0.4272]
    axis: [-0.0759, -0.3579, 0.9307]
    label: workspace-0021
  - position: [0.5757, 0.0183, 0.2323]
    axis: [-0.1001, 0.4574, 0.8836]
    label: workspace-0022
  - position: [0.5885, -0.0280, 0.6216]
    axis: [0.1248, 0.3675, 0.9216]
    label: workspace-0023
  - position: [0.1502, -0.5089, 0.6506]
    axis: [-0.1152, -0.2879, 0.9507]
    label: workspace-0024
  - position: [0.1050, -0.2950, 0.2113]
    axis: [0.0645, 0.4250, 0.9029]
    label: workspace-0025
  - position: [0.3735, 0.6640, 0.1975]
    axis: [0.1647, 0.6530, 0.7393]
    label: workspace-0026
  - position: [0.2340, 0.5536, 0.2128]
    axis: [-0.1914, -0.4335, 0.8806]
    label: workspace-0027
  - position: [0.6478, -0.2789, 0.6917]
    axis: [-0.2688, -0.5664, 0.7790]
    label: workspace-0028
  - position: [0.3940, -0.1297, 0.4771]
    axis: [0.1423, 0.3379, 0.9304]
    label: workspace-0029
  - position: [0.1370, 0.4877, 0.2377]
    axis: [-0.0156, 0.1800, 0.9835]
    label: workspace-0030
  - position: [0.6723, -0.1173, 0.5193]
    axis: [-0.3321, -0.6104, 0.7191]
    label: workspace-0031
  - position: [0.4372, 0.0153, 0.9002]
    axis: [0.3068, -0.1638, 0.9376]
    label: workspace-0032
  - position: [0.4976, -0.0257, 0.7494]
    axis: [-0.6622, 0.1148, 0.7404]
    label: workspace-0033
  - position: [0.6440, 0.3976, 0.5129]
    axis: [0.5824, 0.1174, 0.8044]
    label: workspace-0034
  - position: [0.2500, 0.5737, 0.7514]
    axis: [0.1168, 0.3635, 0.9242]
    label: workspace-0035
  - position: [0.1493, -0.1903, 0.8528]
    axis: [-0.2455, 0.5876, 0.7710]
    label: workspace-0036
  - position: [0.2400, -0.7146, 0.3611]
    axis: [-0.3904, -0.4199, 0.8193]
    label: workspace-0037
  - position: [0.2041, -0.2752, 0.3228]
    axis: [-0.0701, -0.5628, 0.8236]
    label: workspace-0038
  - position: [0.5654, 0.5451, 0.3144]
    axis: [-0.1407, 0.4001, 0.9056]
    label: workspace-0039
  - position: [0.1829, 0.4860, 0.7045]
    axis: [0.0793, 0.0343, 0.9963]
    label: workspace-0040
  - position: [0.4393, -0.2419, 0.6547]
    axis: [0.1431, -0.6152, 0.7753]
    label: workspace-0041
  - position: [0.2227, 0.7502, 0.3431]
    axis: [-0.3205, -0.0478, 0.9460]
    label: workspace-0042
  - position: [0.1495, 0.5386, 0.7640]
    axis: [0.0882, -0.5657, 0.8199]
    label: workspace-0043
  - position: [0.2515, 0.6142, 0.5164]
    axis: [-0.4073, -0.5156, 0.7538]
    label: workspace-0044
  - position: [0.4772, 0.4075, 0.3586]
    axis: [0.1972, -0.2933, 0.9355]
    label: workspace-0045
  - position: [0.5841, -0.0019, 0.8744]
    axis: [-0.0730, -0.0342, 0.9967]
    label: workspace-0046
  - position: [0.2036, -0.2379, 0.8910]
    axis: [-0.1101, -0.1344, 0.9848]
    label: workspace-0047
  - position: [0.1796, -0.5028, 0.8867]
    axis: [0.4542, 0.1090, 0.8842]
    label: workspace-0048
  - position: [0.4232, -0.0809, 0.5674]
    axis: [-0.4945, -0.4639, 0.7350]
    label: workspace-0049
  - position: [0.1219, -0.3996, 0.8742]
    axis: [-0.1504, -0.1716, 0.9736]
    label: workspace-0050
  - position: [0.2788, -0.5540, 0.5363]
    axis: [-0.5649, 0.1737, 0.8067]
    label: workspace-0051
  - position: [0.1995, 0.5058, 0.3560]
    axis: [0.1368, 0.1572, 0.9781]
    label: workspace-0052
  - position: [0.5221, -0.1139, 0.3665]
    axis: [0.2222, 0.2380, 0.9455]
    label: workspace-0053
  - position: [0.5097, 0.4999, 0.6341]
    axis: [0.6225, 0.0959, 0.7767]
    label: workspace-0054
  - position: [0.3259, -0.5507, 0.2655]
    axis: [-0.0491, -0.1186, 0.9917]
    label: workspace-0055
  - position: [0.3461, 0.6454, 0.5540]
    axis: [-0.2635, -0.5925, 0.7612]
    label: workspace-0056
  - position: [0.4976, -0.1577, 0.8685]
    axis: [0.3264, 0.2205, 0.9192]
    label: workspace-0057
  - position: [0.3243, -0.5367, 0.2239]
    axis: [-0.3205, -0.5548, 0.7678]
    label: workspace-0058
  - position: [0.5351, 0.1763, 0.6333]
    axis: [-0.0265, -0.3330, 0.9426]
    label: workspace-0059
  - position: [0.3088, -0.0336, 0.7422]
    axis: [-0.0004, -0.4042, 0.9147]
    label: workspace-0060
