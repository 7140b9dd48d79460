#!/usr/bin/env python3
# How many parts of preprocessed data sets have a ground-truth rotation near an axis-aligned one
# (docs/assembly.md "Refinement"). Needs h5py (Debian python3-h5py: run with /usr/bin/python3).
#   scripts/axis-aligned-poses.py DATASET [DATASET ...]
import sys
import h5py, numpy as np, glob, itertools
from numpy.linalg import det
def quat2mat(q):
    w,x,y,z=q
    return np.array([[1-2*(y*y+z*z),2*(x*y-z*w),2*(x*z+y*w)],[2*(x*y+z*w),1-2*(x*x+z*z),2*(y*z-x*w)],[2*(x*z-y*w),2*(y*z+x*w),1-2*(x*x+y*y)]])
rots=[]
for p in itertools.permutations(range(3)):
    for s in itertools.product([1,-1],repeat=3):
        m=np.zeros((3,3))
        for r in range(3): m[r,p[r]]=s[r]
        if det(m)>0: rots.append(m)
for ds in sys.argv[1:]:
    angs=[]; ident=[]
    for f in sorted(glob.glob(ds+'/shard-*.h5')):
        h=h5py.File(f,'r')
        for k in h['shapes'].keys():
            g=h['shapes'][k]
            for pose in g['poses'][()]:
                R=quat2mat(pose[3:])
                tr=[np.trace(R@a.T) for a in rots]
                best=int(np.argmax(tr))
                angs.append(np.degrees(np.arccos(np.clip((tr[best]-1)/2,-1,1))))
                ident.append(best)
    angs=np.array(angs)
    print(ds, len(angs), 'within 5/10/20 deg of axis-aligned:', [round(float((angs<d).mean()),3) for d in (5,10,20)])
    vals,c=np.unique(ident,return_counts=True); print(' nearest axis rotation histogram (top 6):', sorted(zip(c,vals))[::-1][:6])
