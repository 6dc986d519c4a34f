# Reference values for src/core/method.rs tests: the Wyman, Sloan & Shirley 2013 fits (JCGT 2(2),
# eq. 2 and eq. 3) evaluated and integrated by composite Simpson quadrature with numpy, independent
# of the erf closed form used in Rust. Run: "$(scripts/python-env)" scripts/reference_wyman.py
import numpy as np
def g(l, mu, inv1, inv2):
    t = (l - mu) * np.where(l < mu, inv1, inv2)
    return np.exp(-0.5 * t * t)
def multi(l):
    x = 0.362*g(l,442.0,0.0624,0.0374) + 1.056*g(l,599.8,0.0264,0.0323) - 0.065*g(l,501.1,0.0490,0.0382)
    y = 0.821*g(l,568.8,0.0213,0.0247) + 0.286*g(l,530.9,0.0613,0.0322)
    z = 1.217*g(l,437.0,0.0845,0.0278) + 0.681*g(l,459.0,0.0385,0.0725)
    return np.array([x,y,z])
def single(l):
    x = 1.065*np.exp(-0.5*((l-595.8)/33.33)**2) + 0.366*np.exp(-0.5*((l-446.8)/19.44)**2)
    y = 1.014*np.exp(-0.5*((np.log(l)-np.log(556.3))/0.075)**2)
    z = 1.839*np.exp(-0.5*((np.log(l)-np.log(449.8))/0.051)**2)
    return np.array([x,y,z])
def integ(f, a, b, n=2000001):
    l = np.linspace(a, b, n)
    v = f(l)
    h = (b-a)/(n-1)
    # composite Simpson
    w = np.ones(n); w[1:-1:2]=4; w[2:-1:2]=2
    return (v*w).sum(axis=1)*h/3
np.set_printoptions(precision=15)
for f,name in [(multi,'multi'),(single,'single')]:
    print(name, 'at 600', repr(f(np.array([600.0])).ravel().tolist()), 'at 441.5', f(np.array([441.5])).ravel().tolist())
    for a,b in [(400,410),(550,551),(437,459),(360,830),(380,800)]:
        print(name, a, b, integ(f,a,b).tolist())
