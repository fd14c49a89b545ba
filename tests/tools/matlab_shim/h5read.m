function x = h5read(file, path)
%H5READ Test stand-in for MATLAB's h5read under GNU Octave (see h5_for_octave.py): the
%   dataset with its dimensions reversed and its stored class, as MATLAB returns it.
here = fileparts(mfilename('fullpath'));
tmp = [tempname() '.bin'];
[status, out] = system(sprintf('%s "%s" read "%s" "%s" "%s"', python3(), ...
                               fullfile(here, 'h5_for_octave.py'), file, path, tmp));
if status ~= 0, error('h5read:shim', '%s', out); end
eval(out);  % cls, dims
fid = fopen(tmp, 'r');
x = fread(fid, Inf, ['*' cls]);
fclose(fid);
delete(tmp);
x = reshape(x, dims);
end

function p = python3()
p = getenv('SKYRELAY_PYTHON3');
if isempty(p), p = 'python3'; end
end
